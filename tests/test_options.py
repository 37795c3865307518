"""Every options class treats every field alike: each round-trips through the constructor,
``replace``, ``to_dict`` and pickling; an unknown keyword names the valid ones; a bad value of a
numeric field is an ``InputError`` naming the field, from the constructor and from ``replace``.
"""

from __future__ import annotations

import inspect
import math
import pickle
import re
from typing import Any

import numpy as np
import pytest

import basepose

OptionsClass = (
    type[basepose.SolverOptions] | type[basepose.GridSearchOptions] | type[basepose.PopulationSearchOptions]
)

# A valid value of every field, different from its default.
CHANGED: dict[OptionsClass, dict[str, Any]] = {
    basepose.SolverOptions: {
        "weights": np.arange(1.0, 12.0),
        "task_gain": np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
        "dt": 0.5,
        "joint_limit_gain": np.full(11, 0.3),
        "tolerance": 1e-4,
        "bisection_tolerance": 2e-3,
        "max_iterations": 123,
        "max_restarts": 3,
        "max_linear_error": 0.2,
        "max_angular_error": math.inf,
        "max_joint_step": 0.3,
        "null_space_fade": 0.0,
        "literal_joint_limit_term": True,
        "twist_swing_error": False,
        "lock_joints_at_limits": False,
        "slide_along_obstacles": False,
        "record": True,
        "move_out_of_obstacle": True,
        "activation_distance": 0.2,
        "collision_gain": 3.0,
        "collision_margin": 0.02,
        "self_collision": False,
        "collision_damper": 0.25,
        "collisions_from_start": True,
        "collision_restarts": 5,
        "time_limit": 2.5,
    },
    basepose.GridSearchOptions: {
        "cell_size": 0.05,
        "half_width": 0.8,
        "heading_offsets": np.array([-0.3, 0.0, 0.3]),
        "restarts": 4,
        "seed": 2**64 - 1,
        "score": "joint_limits",
        "ik": basepose.SolverOptions(max_iterations=50),
    },
    basepose.PopulationSearchOptions: {
        "population": 10,
        "max_generations": 0,
        "patience": 2,
        "min_improvement": 0.05,
        "margin": 0.0,
        "heading_spread": 0.5,
        "position_sigma": 0.05,
        "heading_sigma": 0.1,
        "crossover": 1.0,
        "seed": 9,
        "score": "joint_limits",
        "ik": basepose.SolverOptions.paper(),
    },
}

CLASSES = list(CHANGED)
IDS = [cls.__name__ for cls in CLASSES]
FIELDS = [(cls, name) for cls in CLASSES for name in CHANGED[cls]]
FIELD_IDS = [f"{cls.__name__}.{name}" for cls, name in FIELDS]

# Fields whose values are angles: a negative one is valid.
SIGNED = {"heading_offsets"}


def same(a: object, b: object) -> bool:
    """Equal values of the same Python type (numpy arrays compared element by element)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and np.array_equal(a, b)
    return type(a) is type(b) and a == b


def numeric(value: object) -> bool:
    return isinstance(value, (int, float, np.ndarray)) and not isinstance(value, bool)


def bad_values(name: str, value: object) -> list[object]:
    """Negative, NaN and bool stand-ins for a numeric field, in its own shape."""
    bad: list[object] = [] if name in SIGNED else [-1, -1.0]
    bad += [math.nan, True]
    if isinstance(value, np.ndarray):
        bad += [np.full(value.shape, math.nan)] + ([] if name in SIGNED else [np.full(value.shape, -1.0)])
    return bad


def test_every_field_is_a_keyword_of_the_constructor_and_of_replace() -> None:
    for cls in CLASSES:
        fields = list(cls().to_dict())
        assert fields == list(CHANGED[cls]), cls.__name__
        assert list(inspect.signature(cls).parameters) == fields, cls.__name__
        assert list(inspect.signature(cls().replace).parameters) == fields, cls.__name__


@pytest.mark.parametrize(("cls", "name"), FIELDS, ids=FIELD_IDS)
def test_a_field_round_trips(cls: OptionsClass, name: str) -> None:
    default = cls()
    value = CHANGED[cls][name]
    changed = cls(**{name: value})
    assert same(getattr(changed, name), value)
    assert same(changed.to_dict()[name], value)
    assert changed != default and default.replace(**{name: value}) == changed
    assert changed.replace(**{name: getattr(default, name)}) == default
    assert cls(**changed.to_dict()) == changed
    copy = pickle.loads(pickle.dumps(changed, protocol=pickle.HIGHEST_PROTOCOL))
    assert copy == changed and same(getattr(copy, name), value)
    assert f"{name}=" in repr(changed)
    # Every getter returns the type its field's to_dict entry has.
    for field, entry in default.to_dict().items():
        assert same(getattr(default, field), entry), field


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_every_field_at_once_round_trips(cls: OptionsClass) -> None:
    changed = cls(**CHANGED[cls])
    assert changed == cls().replace(**CHANGED[cls])
    for name, value in CHANGED[cls].items():
        assert same(getattr(changed, name), value), name
    copy = pickle.loads(pickle.dumps(changed))
    assert copy == changed and cls(**copy.to_dict()) == changed
    assert repr(copy) == repr(changed) and repr(changed).startswith(f"{cls.__name__}(")


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_an_unknown_keyword_names_the_valid_ones(cls: OptionsClass) -> None:
    message = re.escape(f'{cls.__name__} has no option "bogus"; its options are: {", ".join(CHANGED[cls])}')
    with pytest.raises(basepose.InputError, match=message):
        cls(bogus=1)
    with pytest.raises(basepose.InputError, match=message):
        cls().replace(bogus=1)


NUMERIC = [(cls, name) for cls, name in FIELDS if numeric(CHANGED[cls][name])]


@pytest.mark.parametrize(("cls", "name"), NUMERIC, ids=[f"{c.__name__}.{n}" for c, n in NUMERIC])
def test_a_bad_number_is_an_input_error_naming_the_field(cls: OptionsClass, name: str) -> None:
    for bad in bad_values(name, CHANGED[cls][name]):
        with pytest.raises(basepose.InputError, match=rf"\b{name}\b"):
            cls(**{name: bad})
        with pytest.raises(basepose.InputError, match=rf"\b{name}\b"):
            cls().replace(**{name: bad})


@pytest.mark.parametrize(("cls", "name"), FIELDS, ids=FIELD_IDS)
def test_a_value_of_the_wrong_type_is_an_input_error_naming_the_field(cls: OptionsClass, name: str) -> None:
    value = CHANGED[cls][name]
    wrong: object = "fast" if not isinstance(value, str) else 3
    with pytest.raises(basepose.InputError, match=rf"\b{name}\b"):
        cls(**{name: wrong})


def test_the_search_options_refuse_what_their_searches_refuse() -> None:
    """The constructors check the options as the searches do, the nested ``ik`` included."""
    for call, message in [
        (lambda: basepose.GridSearchOptions(cell_size=0.0), "grid search option cell_size is 0"),
        (lambda: basepose.GridSearchOptions(half_width=math.inf), "grid search option half_width is inf"),
        (lambda: basepose.GridSearchOptions(cell_size=1e-6), "grid search option half_width"),
        (lambda: basepose.GridSearchOptions(heading_offsets=[]), "grid search option heading_offsets"),
        (lambda: basepose.GridSearchOptions(restarts=0), "grid search option restarts is 0"),
        (lambda: basepose.PopulationSearchOptions(population=1), "population search option population is 1"),
        (lambda: basepose.PopulationSearchOptions(patience=0), "population search option patience is 0"),
        (
            lambda: basepose.PopulationSearchOptions(crossover=1.5),
            "population search option crossover is 1.5",
        ),
        (lambda: basepose.PopulationSearchOptions().replace(position_sigma=0.0), "position_sigma is 0"),
    ]:
        with pytest.raises(basepose.InputError, match=message):
            call()
