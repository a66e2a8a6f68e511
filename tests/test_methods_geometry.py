"""Methods 2-3: the conicity contact-angle option through the model file, and bad input."""

import pytest

from exurail.errors import InputError, ModelFileError
from exurail.methods import make_method
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track


def test_conicity_contact_angles_key(tmp_path):
    model = load_model()
    assert model["conicity_contact_angles"] == "rolled"
    track = build_track(model, "new")
    for v in ("constant", "rolled"):
        m = build_method("conicity", track, model.set([f"conicity_contact_angles={v}"]))
        assert m.contact_angles == v and m.describe()["contact_angles"] == v
        g = m.geometry([0.0, 0.003])
        if v == "constant":
            assert list(g["delta_left_rad"]) == [m.contact_angle] * 2
            assert g["z_m"][0] == g["z_m"][1] and g["roll_rad"][1] == 0.0
        else:
            assert g["delta_left_rad"][1] == pytest.approx(m.contact_angle + g["roll_rad"][1])
            assert g["z_m"][1] > g["z_m"][0] and g["roll_rad"][1] > 0
    with pytest.raises(ModelFileError, match="conicity_contact_angles = 'tilted'"):
        model.set(["conicity_contact_angles=tilted"])
    p = tmp_path / "m.toml"
    p.write_text('[contact]\nconicity_contact_angles = "Rolled"\n')
    with pytest.raises(ModelFileError, match="expected constant or rolled"):
        load_model(p)
    with pytest.raises(InputError, match="contact_angles"):
        make_method("conicity", track, contact_angles="tilted")
