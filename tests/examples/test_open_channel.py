"""``examples/open_channel``: a coupled run between a VoF inlet and a VoF outlet."""

from example_run import particles_of_fluid, run_case


def test_slugs_through_the_sph_band_balance_each_fluid(tmp_path):
    s = run_case("open_channel", tmp_path, 1.5)
    assert s["mode"] == "coupled" and s["stable"] and s["sph_steps"] > 1500
    # storage = inflow - outflow per fluid (measured 4e-15 and 1e-15)
    assert max(abs(v) for v in s["mass_drift"].values()) < 1e-12
    # the inlet's flux: slugs of the second fluid during 0.7 of the 1.5 time units, at
    # U = 1 through a unit height (measured 0.690: the step-wise switch of the slugs);
    # none of it has reached the outlet yet
    m = s["mass"]
    assert abs(m["inflow"]["b"] - 0.7) < 0.02
    assert abs(m["final"]["b"] - m["inflow"]["b"]) < 1e-12
    # the second fluid went through the band: particles of it in the SPH
    b = particles_of_fluid(tmp_path, 1)
    assert b[0] == 0 and max(b) > 100
