"""Screen regions of a frame, and whole frames of a sequence, as Ray tasks on a local
cluster (a head and two worker processes): the driver's assembled image is the one-machine
image bit for bit, and a worker that dies mid-frame (``os._exit`` in its task, once,
signalled through a file) has its region rendered again by a retry (Ray ``max_retries``)."""

import os

import numpy as np
import pytest

ray = pytest.importorskip("ray", reason="ray is not installed (pip install 'renderants[cluster]')")

import runtime  # noqa: E402
from runtime.multidevice.ray_cluster import connect, render_on_ray, render_sequence_on_ray  # noqa: E402
from tests.runtime.render.golden_images import small_scene  # noqa: E402


def test_cli_ray_local_writes_the_one_machine_image(tmp_path):
    """``renderants scene.rib --ray local`` (its own local cluster) writes the same pixels as
    a one-machine render (runs first: no cluster of this process is up yet)."""
    import subprocess
    import sys

    from tests.runtime.multidevice.skewed_scene import skewed_rib
    oiio = pytest.importorskip("OpenImageIO")
    rib = tmp_path / "scene.rib"
    rib.write_text(skewed_rib(3, (48, 36)))
    paths = []
    for extra in ([], ["--ray", "local"]):
        out = tmp_path / f"out{len(paths)}.tif"
        done = subprocess.run([sys.executable, "-m", "runtime.cli", str(rib), "-o", str(out), *extra],
                              capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
        paths.append(str(out))
    a, b = (oiio.ImageBuf(p).get_pixels() for p in paths)
    assert np.array_equal(a, b)


@pytest.fixture(scope="module")
def cluster():
    if ray.is_initialized():
        ray.shutdown()
    connect("local", num_cpus=2)
    yield ray
    ray.shutdown()


@pytest.fixture(scope="module")
def spheres():
    scene = small_scene("spheres")
    return scene, runtime.render(scene, write=False)


def assert_same(a, b):
    assert sorted(a.images) == sorted(b.images)
    for name in a.images:
        assert np.array_equal(a.images[name], b.images[name]), name


def test_frame_regions_as_ray_tasks_match_one_machine(cluster, spheres):
    scene, one = spheres
    result = render_on_ray(scene, tiles=6, write=False)
    assert_same(one, result)
    assert result.stats["ray_tasks"] == 6
    assert result.stats["grids"] >= one.stats["grids"]


def test_a_worker_dying_mid_frame_is_retried(cluster, spheres, tmp_path):
    scene, one = spheres
    flag = str(tmp_path / "died-once")

    def die_once(rect, flag=flag):          # runs in the worker before its region
        import os
        if not os.path.exists(flag):
            open(flag, "w").close()
            os._exit(1)                      # the worker process dies, no exception

    result = render_on_ray(scene, tiles=4, write=False, before_tile=die_once)
    assert os.path.exists(flag)              # a worker did die
    assert_same(one, result)
    assert result.stats["ray_tasks"] == 4


def test_a_sequence_of_frames_as_ray_tasks(cluster, spheres):
    scene, one = spheres
    curves = small_scene("curves")
    results = render_sequence_on_ray([scene, curves], write=False)
    assert_same(one, results[0])
    assert_same(runtime.render(curves, write=False), results[1])


def test_imager_and_post_run_on_the_driver_after_assembly(cluster):
    from runtime.ri import parse_rib_string
    from tests.runtime.multidevice.test_multidevice_effects import IMAGER_SCENE
    scene = parse_rib_string(IMAGER_SCENE)

    def post(images):
        return {k: v * 0.5 for k, v in images.items()}

    one = runtime.render(scene, write=False, post=post)
    result = render_on_ray(scene, tiles=4, write=False, post=post)
    assert_same(one, result)
