# Reference paths (tables, spline fit of centre lines), the curvilinear frame and 2-D geometry: what a planner of its
# own needs beside the kernel.
fastfrenet_add_layer(frame
  SOURCES src/curvilinear_frame.cpp src/geometry.cpp src/reference_path.cpp src/spline_fit.cpp
  DEPENDS fastfrenet::kernels
)
