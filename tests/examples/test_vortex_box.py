"""The example of a user's own case (``examples/vortex_box``): a scene file and its
``.geo`` mesh, run from the command line as a user runs it."""

from example_run import particles_of_fluid, run_case


def test_vortex_box_runs_from_its_file_conserving_each_fluid(tmp_path):
    s = run_case("vortex_box", tmp_path, 1.0)
    assert s["mode"] == "coupled" and s["stable"]
    assert s["sph_steps"] > 2 * s["steps"]           # multi-rate on the user's triangles
    # measured: 4.6e-16 (liquid) and 1.5e-11 (the drop, 3 % of the mass)
    assert max(abs(v) for v in s["mass_drift"].values()) < 1e-10
    # the drop's edge passes through the SPH patch
    drop = particles_of_fluid(tmp_path, 1)
    assert drop[0] == 0 and max(drop) > 0
