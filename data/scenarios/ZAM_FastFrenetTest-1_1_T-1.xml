<?xml version="1.0" encoding="UTF-8"?>
<commonRoad commonRoadVersion="2020a" benchmarkID="ZAM_FastFrenetTest-1_1_T-1" date="2026-12-13" author="FastFrenet"
            affiliation="FastFrenet" source="hand-written" timeStepSize="0.1">
  <location>
    <geoNameId>-999</geoNameId>
    <gpsLatitude>999</gpsLatitude>
    <gpsLongitude>999</gpsLongitude>
  </location>
  <scenarioTags>
    <urban/>
    <multiLane/>
  </scenarioTags>
  <lanelet id="1">
    <leftBound><point><x>0</x><y>3.5</y></point><point><x>50</x><y>3.5</y></point></leftBound>
    <rightBound><point><x>0</x><y>0</y></point><point><x>50</x><y>0</y></point></rightBound>
    <successor ref="3"/>
    <adjacentLeft ref="2" drivingDir="same"/>
    <laneletType>urban</laneletType>
    <trafficSignRef ref="100"/>
  </lanelet>
  <lanelet id="2">
    <leftBound><point><x>0</x><y>7</y></point><point><x>50</x><y>7</y></point></leftBound>
    <rightBound><point><x>0</x><y>3.5</y></point><point><x>50</x><y>3.5</y></point></rightBound>
    <adjacentRight ref="1" drivingDir="same"/>
  </lanelet>
  <lanelet id="3">
    <leftBound><point><x>50</x><y>3.5</y></point><point><x>80</x><y>3.5</y></point></leftBound>
    <rightBound><point><x>50</x><y>0</y></point><point><x>80</x><y>0</y></point></rightBound>
    <predecessor ref="1"/>
  </lanelet>
  <trafficSign id="100"><trafficSignElement><trafficSignID>274</trafficSignID><additionalValue>13.89</additionalValue></trafficSignElement></trafficSign>
  <staticObstacle id="20">
    <type>parkedVehicle</type>
    <shape><rectangle><length>4.5</length><width>1.8</width></rectangle></shape>
    <initialState><position><point><x>30</x><y>5.25</y></point></position><orientation><exact>0</exact></orientation>
      <time><exact>0</exact></time></initialState>
  </staticObstacle>
  <dynamicObstacle id="21">
    <type>car</type>
    <shape><rectangle><length>4.5</length><width>1.8</width></rectangle></shape>
    <initialState><position><point><x>10</x><y>1.75</y></point></position><orientation><exact>0</exact></orientation>
      <time><exact>0</exact></time><velocity><exact>10</exact></velocity></initialState>
    <trajectory>
      <state><position><point><x>10</x><y>1.75</y></point></position><orientation><exact>0</exact></orientation><time><exact>0</exact></time><velocity><exact>10</exact></velocity></state>
      <state><position><point><x>11</x><y>1.75</y></point></position><orientation><exact>0</exact></orientation><time><exact>1</exact></time><velocity><exact>10</exact></velocity></state>
      <state><position><point><x>12</x><y>1.75</y></point></position><orientation><exact>0</exact></orientation><time><exact>2</exact></time><velocity><intervalStart>9</intervalStart><intervalEnd>11</intervalEnd></velocity></state>
    </trajectory>
  </dynamicObstacle>
  <dynamicObstacle id="22">
    <type>pedestrian</type>
    <shape><circle><radius>0.4</radius></circle></shape>
    <initialState><position><point><x>40</x><y>-2</y></point></position><orientation><exact>1.57</exact></orientation>
      <time><exact>0</exact></time><velocity><exact>1.2</exact></velocity></initialState>
  </dynamicObstacle>
  <planningProblem id="30">
    <initialState><position><point><x>4</x><y>1.75</y></point></position><orientation><exact>0</exact></orientation>
      <time><exact>0</exact></time><velocity><exact>8</exact></velocity><yawRate><exact>0</exact></yawRate>
      <slipAngle><exact>0</exact></slipAngle></initialState>
    <goalState>
      <position><lanelet ref="3"/></position>
      <time><intervalStart>40</intervalStart><intervalEnd>60</intervalEnd></time>
      <velocity><intervalStart>5</intervalStart><intervalEnd>15</intervalEnd></velocity>
    </goalState>
    <goalState>
      <position><rectangle><length>10</length><width>3</width><orientation>0</orientation><center><x>70</x><y>1.75</y></center></rectangle></position>
      <time><intervalStart>40</intervalStart><intervalEnd>80</intervalEnd></time>
      <orientation><intervalStart>-0.5</intervalStart><intervalEnd>0.5</intervalEnd></orientation>
    </goalState>
  </planningProblem>
</commonRoad>
