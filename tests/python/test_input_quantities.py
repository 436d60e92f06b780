"""What an input is: theta1c with a bar is the swashplate's command, without one the blade's
cyclic pitch (simmodheli.helicopter.INPUT_QUANTITIES). The quantity survives into the linear
model and its StateSpace, a flybarless model can take its cyclic through the mixer, and a Bode
overlay of the two kinds refuses to mislead."""
import numpy as np
import pytest

import simmodheli as smh
from simmodheli import sysid
from simmodheli.helicopter import INPUT_QUANTITIES
from simmodheli.sysid import log_examples


@pytest.fixture(scope="module")
def pair():
    bar = smh.Helicopter()
    flybarless = bar.with_options(flybar="none")
    return bar.linearize(bar.trim()), flybarless.linearize(flybarless.trim())


def test_the_quantity_of_each_input(pair):
    bar, flybarless = pair
    assert bar.input_quantities == ["blade_pitch", "swashplate_cyclic", "swashplate_cyclic", "blade_pitch"]
    assert flybarless.input_quantities == ["blade_pitch"] * 4
    assert set(bar.input_quantities) <= set(INPUT_QUANTITIES)
    assert smh.Helicopter(rotor_speed="throttle").input_quantities[-1] == "throttle"
    p = smh.load_preset("xtreme")
    assert bar.mixer_ratio == pytest.approx(p.mixer_l1 / (p.mixer_l1 + p.mixer_l2))
    assert bar.to_statespace().input_quantities == tuple(bar.input_quantities)
    assert bar.select(["u", "w", "q", "theta"]).input_quantities == bar.input_quantities


def test_a_flybarless_model_through_the_mixer(pair):
    """The blade-cyclic columns of B times c1, the others untouched; a model with a bar is
    returned as it is."""
    bar, flybarless = pair
    through = flybarless.as_swashplate_inputs()
    c1 = flybarless.mixer_ratio
    for j, name in enumerate(flybarless.input_names):
        scale = c1 if name in ("theta1c", "theta1s") else 1.0
        np.testing.assert_array_equal(through.B[:, j], flybarless.B[:, j] * scale)
    assert through.input_quantities == bar.input_quantities
    np.testing.assert_array_equal(through.A, flybarless.A)
    assert bar.as_swashplate_inputs() == bar
    # -6.5 dB between the two kinds of the same name at every frequency
    w = np.geomspace(1, 100, 5)
    h0 = sysid.model_response(flybarless, w, ["p"], ["theta1c"])[0, 0]
    h1 = sysid.model_response(through, w, ["p"], ["theta1c"])[0, 0]
    np.testing.assert_allclose(20 * np.log10(np.abs(h1 / h0)), 20 * np.log10(c1), rtol=1e-12)
    with pytest.raises(ValueError, match="mixer_ratio = 2"):
        flybarless.as_swashplate_inputs(2.0)


def test_a_bode_overlay_of_two_quantities_is_refused(pair):
    pytest.importorskip("matplotlib")
    from simmodheli._plotting import pyplot

    plt = pyplot()
    bar, flybarless = pair
    rec = log_examples.example_record(duration=20.0)
    fr = sysid.frequency_response(rec, inputs=["theta1c"], outputs=["p"], f_min_hz=0.6, f_max_hz=5.0)
    with pytest.raises(ValueError, match="theta1c are different quantities.*as_swashplate_inputs"):
        fr.plot(model={"bar": bar, "flybarless": flybarless})
    fig = fr.plot(model={"bar": bar, "flybarless, through the mixer": flybarless.as_swashplate_inputs()})
    plt.close(fig)
