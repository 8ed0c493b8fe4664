"""Geometry, presets (Fig. 2), structural operations and parameter sets."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mfcbench.airframe import (
    PARAMETER_SETS,
    PRESETS,
    AddCoaxial,
    CharacteristicAngles,
    Rotate,
    RotorPairs,
    main_configuration,
    make_airframe,
)


def test_main_configuration_pairs_are_opposite() -> None:
    for pairs in (2, 3, 4):
        layout = main_configuration(pairs, 0.3)
        for i in range(pairs):
            a, b = layout[i], layout[i + pairs]
            assert math.isclose((b.angle_rad - a.angle_rad) % (2 * math.pi), math.pi)
            assert a.arm_m == b.arm_m
        assert sum(r.spin for r in layout) == 0


def test_rotation_turns_x4_into_plus4() -> None:
    layout = Rotate(math.pi / 4)(main_configuration(2, 1.0))
    angles = [math.degrees(r.angle_rad) for r in layout]
    assert angles == pytest.approx([90.0, 180.0, 270.0, 360.0])


def test_characteristic_angles_keep_symmetry() -> None:
    layout = CharacteristicAngles((math.radians(120),))(main_configuration(2, 1.0))
    deg = [math.degrees(r.angle_rad) for r in layout]
    assert deg == pytest.approx([30, 150, 210, 330])
    with pytest.raises(ValueError, match="characteristic angles"):
        CharacteristicAngles((math.radians(200),))(main_configuration(2, 1.0))


def test_coaxial_doubles_rotors_with_opposite_spin() -> None:
    layout = AddCoaxial()(main_configuration(2, 1.0))
    assert len(layout) == 8
    for upper, lower in zip(layout[:4], layout[4:], strict=True):
        assert upper.position_m == lower.position_m
        assert upper.spin == -lower.spin


def test_rotor_pairs_builds_hexa() -> None:
    assert len(RotorPairs(3)(main_configuration(2, 1.0))) == 6


def test_every_preset_has_its_centre_of_thrust_on_the_cog(preset_name: str) -> None:
    af = make_airframe(preset_name)
    pos = np.array([r.position_m for r in af.rotors])
    assert np.allclose(pos.sum(axis=0), 0.0, atol=1e-12)
    assert sum(r.spin for r in af.rotors) == 0


def test_fig2_names_and_rotor_counts() -> None:
    counts = {name: make_airframe(name).n_rotors for name in PRESETS}
    assert counts == {
        "X4": 4,
        "+4": 4,
        "H4": 4,
        "V4": 4,
        "X8-coaxial": 8,
        "X6": 6,
        "+6": 6,
        "H6": 6,
        "X8": 8,
        "diamond-8": 8,
        "square-8": 8,
        "V8": 8,
    }


def test_overrides_and_parameter_sets() -> None:
    af = make_airframe("X4", "f450", mass_kg=1.5, arm_m=0.3)
    assert af.mass_kg == 1.5
    assert af.rotors[0].arm_m == pytest.approx(0.3)
    assert af.thrust_coeff == PARAMETER_SETS["f450"].thrust_coeff
    with pytest.raises(KeyError, match="unknown airframe override"):
        make_airframe("X4", wingspan=3)
    with pytest.raises(KeyError, match="unknown parameter set"):
        make_airframe("X4", "nope")
    with pytest.raises(ValueError, match="mass_kg must be > 0"):
        make_airframe("X4", mass_kg=-1.0)
    for p in PARAMETER_SETS.values():
        assert p.source


def test_os4_blade_element_coefficients_are_physical() -> None:
    aero = PARAMETER_SETS["os4"].aero
    # linearised BET about hover (Bouabdallah 2007): both positive, order 1e-4 and 1e-5
    assert 1e-5 < aero.hub_force_coeff < 1e-3
    assert 1e-6 < aero.rolling_moment_coeff < 1e-4
