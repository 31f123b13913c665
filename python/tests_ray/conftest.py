"""The scale-out engine on a real two-node Ray cluster on this machine (issue 16), in a pytest process of its own
(scripts/test runs it after python/tests): frenetix 0.4.0, which the main suite imports, aborts at interpreter
exit when ray was imported before it, so the two never share a process."""
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(ROOT, "data", "scenarios")
SHARED = os.environ.get("FASTFRENET_SHARED_SCENARIOS", os.path.join(ROOT, "..", "shared", "scenarios"))
if not os.path.isdir(SHARED) and os.path.isdir("/work/shared/scenarios"):
    SHARED = "/work/shared/scenarios"  # clean clones elsewhere on the development machines (as CMakeLists.txt)
# Shared scenarios that end in different ways (goal_reached, collision, time_limit, off_road), 0.03-0.15 s each.
SAMPLE = ["ZAM_Tjunction-1_1_T-1.xml", "USA_US101-14_1_T-1.xml", "DEU_Moelln-12_1_T-1.xml",
          "FRA_MoissyCramayel-2_1_T-1.xml", "DEU_Lohmar-38_1_T-1.xml", "DEU_Flensburg-29_1_T-1.xml",
          "DEU_Muc-28_2_T-1.xml"]


@pytest.fixture(scope="session")
def cluster():
    """A head node and a second node, one CPU each, started and stopped here; the driver is connected to it."""
    import ray
    from ray.cluster_utils import Cluster
    c = Cluster(initialize_head=True, head_node_args={"num_cpus": 1, "include_dashboard": False})
    c.add_node(num_cpus=1)
    c.wait_for_nodes()
    ray.init(address=c.address, log_to_driver=False)
    yield c
    ray.shutdown()
    c.shutdown()


@pytest.fixture(scope="session")
def sample():
    """The project's scenarios and, where ../shared is there, the shared sample."""
    files = [os.path.join(DATA, f) for f in sorted(os.listdir(DATA)) if f.endswith(".xml")]
    files += [os.path.join(SHARED, f) for f in SAMPLE if os.path.exists(os.path.join(SHARED, f))]
    return files
