import pytest

from tensegrity_pneumatics.parameters import load_parameters


def test_defaults_are_table_6_2():
    p = load_parameters()
    assert p.supply_pressure == 7e5 and p.atmospheric_pressure == 1.01325e5
    assert p.valve.supply_area == 0.37e-6 and p.valve.discharge_area == 0.435e-6
    assert p.valve.response_time == 0.01 and p.supply_line.loss_scale == 50.0
    assert p.muscle.volume_intercept == 6.735 and p.muscle.volume_slope == -0.00568


@pytest.mark.parametrize(
    'overrides, match',
    [
        ({'valve': {'supply_aera': 1e-7}}, 'valve: unknown key'),
        ({'supply_pressure': -1.0}, 'supply_pressure: -1.0 out of range'),
        ({'supply_line': {'model': 'laminar'}}, 'supply_line.model'),
        ({'muscle': {'volume_intercept': 'big'}}, 'muscle.volume_intercept: expected a number'),
        ({'supply_line': {'enabled': 'yes'}}, 'supply_line.enabled'),
    ],
)
def test_bad_values_name_the_field(overrides, match):
    with pytest.raises(ValueError, match=match):
        load_parameters(overrides=overrides)


def test_file_override(tmp_path):
    f = tmp_path / 'p.yaml'
    f.write_text('muscle:\n  volume_intercept: 5.666\n')
    assert load_parameters(f).muscle.volume_intercept == 5.666
    f.write_text('[1, 2]')
    with pytest.raises(ValueError, match='mapping'):
        load_parameters(f)
    with pytest.raises(ValueError, match='cannot read'):
        load_parameters(tmp_path / 'missing.yaml')
