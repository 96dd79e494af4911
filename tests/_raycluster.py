"""One real Ray instance for the whole test session (starting Ray takes seconds): num_cpus=2,
no dashboard, shut down at the end. Test modules import the fixture from here."""

import pytest


@pytest.fixture(scope="session")
def ray_cluster():
    ray = pytest.importorskip("ray")
    started = False
    if not ray.is_initialized():
        ray.init(num_cpus=2, include_dashboard=False, logging_level="WARNING")
        started = True
    yield ray
    if started:
        ray.shutdown()
