"""The Python module `droplet` (python/droplet_module.cpp) against the droplet executable and
against free fall. Run by ctest (test PythonModule) with PYTHONPATH at <build dir>/python and
DROPLET_BINARY the executable; by hand:

    PYTHONPATH=build/release/python DROPLET_BINARY=build/release/cli/droplet \
        python3 -m pytest tests/python
"""

import math
import os
import re
import subprocess

import numpy as np
import pytest

import droplet

# A coarse default scene: about 270 particles, so a run of 0.01 s takes well under a second.
COARSE = [("fluid.particle_spacing", "5e-4"), ("threads", "2")]


def coarse_scene(extra=()):
    scene = droplet.Scene.default()
    for key, value in [*COARSE, *extra]:
        scene.set(key, value)
    return scene


def read_ascii_frame(path):
    """The arrays of an ascii frame (output.frames: ascii), by name, as the file holds them:
    shortest round-trip text, so float() gives the doubles that were written."""
    text = open(path).read()
    arrays = {}
    for name, components, body in re.findall(
        r'<DataArray type="\w+" Name="(\w+)" NumberOfComponents="(\d)" format="ascii">\s*'
        r"(.*?)</DataArray>", text, re.S):
        values = np.array([float(v) for v in body.split()])
        arrays[name] = values.reshape(-1, 3) if components == "3" else values
    return arrays


@pytest.fixture(scope="module")
def droplet_run(tmp_path_factory):
    """`droplet run` of the coarse default scene for 0.01 s, one frame at its end, ascii."""
    out = tmp_path_factory.mktemp("run") / "out"
    sets = [*COARSE, ("time.end", "0.01"), ("time.output_interval", "0.01"),
            ("output.frames", "ascii")]
    command = [os.environ["DROPLET_BINARY"], "run", "-o", str(out), "--quiet"]
    for key, value in sets:
        command += ["--set", f"{key}={value}"]
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    return out


def test_positions_are_an_n_by_3_float64_copy():
    sim = droplet.Simulation(coarse_scene())
    x = sim.positions()
    assert x.dtype == np.float64
    assert x.ndim == 2 and x.shape[1] == 3
    assert x.shape[0] == sim.particle_count == sim.measures()["particles"] > 100
    x[:] = 0.0  # a copy: the simulation's own positions are untouched
    assert np.any(sim.positions() != 0.0)
    # The drop's centroid as the scene places it (drops[0].position of the default scene).
    centroid = sim.positions().mean(axis=0)
    assert np.allclose(centroid, [-0.011908, 0.0, 0.009375], atol=5e-4 / 2)


def test_advance_is_a_duration():
    sim = droplet.Simulation(coarse_scene())
    sim.advance(0.002)
    first = sim.time
    assert first >= 0.002
    sim.advance(0.002)
    assert sim.time >= first + 0.002
    assert sim.time < first + 0.002 + 0.002  # one step past at most, and steps are far shorter
    with pytest.raises(ValueError, match="duration"):
        sim.advance(-1.0)


def test_advance_in_two_calls_takes_the_steps_of_one():
    # A call's end does not change the step size: advance(a) then advance(b) lands on a step of
    # the single call's sequence, the one a single call to the time they reached stops at.
    split = droplet.Simulation(coarse_scene())
    split.advance(0.005)
    split.advance(0.005)
    whole = droplet.Simulation(coarse_scene())
    whole.advance(split.time)
    assert whole.steps == split.steps and whole.time == split.time
    assert np.array_equal(whole.positions(), split.positions())


def test_a_drop_falls_as_g_t2_over_2_before_it_touches_anything():
    # The default drop 2 cm up instead of resting on the plate: it falls about 18 mm before it
    # reaches the plate (0.06 s); 0.02 s is well before. Air and plate at the drop's 20 degC, so
    # no particle evaporates (which would move the centroid). Sato's drag off: the paper's drag
    # acts on every particle that feels tension (engine/sato_drag.h), in flight too, and with
    # the default k_r the drop falls only 0.79 of g t^2 / 2 in 0.02 s.
    scene = coarse_scene([("drops.0.position", [0.0, 0.0, 0.02]), ("air.temperature", 20.0),
                          ("surfaces.0.temperature", 20.0), ("model.drag_kr", 0.0)])
    sim = droplet.Simulation(scene)
    z0 = sim.measures()["centroid_z"]
    n0 = sim.particle_count
    sim.advance(0.02)
    t = sim.time
    assert sim.particle_count == n0
    assert sim.measures()["contact_particles"] == 0
    g = 9.81
    fall = z0 - sim.measures()["centroid_z"]
    # The internal forces (pressure, viscosity, tension with each drop's net tension removed)
    # sum to zero, and the kick-drift-kick step integrates a constant acceleration exactly, so
    # the centroid falls g t^2 / 2 up to rounding: the sum of N positions to 1e-16 relative per
    # step, over t / dt steps (about 360 here). 1e-9 of the fall is far above that (measured:
    # 2e-15) and far below any force that does not cancel (the drag above: 0.21 of it).
    assert fall == pytest.approx(0.5 * g * t * t, rel=1e-9)
    vz = sim.measures()["velocity_z"]
    assert vz == pytest.approx(-g * t, rel=1e-9)


def test_set_of_an_unknown_key_raises_naming_it():
    scene = droplet.Scene.default()
    with pytest.raises(droplet.SceneError, match=r"--set fluid\.bogus: unknown field"):
        scene.set("fluid.bogus", 1.0)
    with pytest.raises(ValueError, match="expected one of: .*particle_spacing"):
        scene.set("fluid.bogus", 1.0)  # SceneError is a ValueError; the message lists the keys
    assert scene.overrides == []


def test_set_of_a_bad_value_raises_naming_the_key_and_what_is_expected():
    scene = droplet.Scene.default()
    with pytest.raises(droplet.SceneError, match=r'--set fluid\.cfl: expected a number, got "abc"'):
        scene.set("fluid.cfl", "abc")
    with pytest.raises(droplet.SceneError, match=r"--set fluid\.cfl: must be in \(0, 1\], got -1"):
        scene.set("fluid.cfl", -1)
    with pytest.raises(TypeError, match="fluid.cfl"):
        scene.set("fluid.cfl", {"a": 1})
    assert scene.overrides == []  # the scene is as before the bad values
    scene.set("fluid.cfl", 0.2)
    scene.set("drops.0.position", (0.0, 0.0, 0.01))
    assert scene.overrides == [("fluid.cfl", "0.2"), ("drops.0.position", "[0, 0, 0.01]")]
    assert "cfl: 0.2" in scene.yaml()


def test_load_reads_a_scene_file_and_names_a_missing_one(tmp_path):
    here = os.path.dirname(os.path.abspath(__file__))
    scene = droplet.Scene.load(os.path.join(here, "..", "..", "scenes", "sessile.yaml"))
    assert scene.name != droplet.Scene.default().name
    missing = tmp_path / "none.yaml"
    with pytest.raises(droplet.SceneError, match=re.escape(str(missing))):
        droplet.Scene.load(missing)


def test_field_names_are_the_arrays_of_a_frame(droplet_run):
    frame = read_ascii_frame(droplet_run / "frames" / "frame_00001.vtp")
    assert droplet.field_names() == list(frame)
    sim = droplet.Simulation(coarse_scene())
    n = sim.particle_count
    for name in droplet.field_names():
        values = sim.field(name)
        assert values.shape[0] == n and values.ndim == frame[name].ndim, name
    assert sim.field("id").dtype == np.uint32
    assert np.array_equal(sim.field("position"), sim.positions())
    with pytest.raises(KeyError, match="no particle field 'temprature'.*temperature"):
        sim.field("temprature")


def test_measures_keys_are_the_series_csv_header(droplet_run):
    header = open(droplet_run / "series.csv").readline().strip().split(",")
    sim = droplet.Simulation(coarse_scene())
    assert list(sim.measures()) == header
    assert droplet.measure_names() == header


def test_the_same_scene_gives_the_bits_of_droplet_run(droplet_run):
    # droplet_run wrote frame 1 at the first step past t = 0.01 s, as advance(0.01) stops.
    sim = droplet.Simulation(coarse_scene())
    sim.advance(0.01)
    frame = read_ascii_frame(droplet_run / "frames" / "frame_00001.vtp")
    assert sim.particle_count == len(frame["position"])
    assert np.array_equal(sim.positions(), frame["position"])  # every bit
    assert np.array_equal(sim.field("velocity"), frame["velocity"])
    assert np.array_equal(sim.field("density"), frame["density"])
    # The last row of series.csv is that frame's: every column the same number.
    lines = open(droplet_run / "series.csv").read().split()
    row = dict(zip(lines[0].split(","), lines[-1].split(",")))
    measures = sim.measures()
    assert measures["time"] == sim.time == float(row["time"])
    for name, cell in row.items():
        value = float(cell)
        assert (math.isnan(value) and math.isnan(measures[name])) or measures[name] == value, name
