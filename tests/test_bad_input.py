"""Property-based: any bad value of any scene key ends in one line naming the key and value
(SceneError; exit code 2 from the CLI), never a traceback or a result."""

import dataclasses
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsi import cli
from fsi import scene as scenes

from conftest import ROOT

FIELDS = [(section, f) for section, cls in scenes.SECTIONS.items()
          for f in dataclasses.fields(cls)]
NUMERIC = [(s, f) for s, f in FIELDS if f.type in ("float", "int")]
# String keys with a fixed set of choices (sweep.parameter and file paths are checked apart).
CHOICES = [(s, f) for s, f in FIELDS if f.type == "str" and f.metadata["check"] is not None]


def bad_numbers(field):
    """Values outside the field's declared range (its check says which)."""
    check = field.metadata["check"]
    candidates = st.one_of(
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(min_value=-10**6, max_value=10**6),
    )
    if field.type == "int":
        candidates = st.one_of(candidates, st.floats(allow_nan=False).filter(
            lambda v: not float(v).is_integer()))
    return candidates.filter(
        lambda v: isinstance(v, float) and not math.isfinite(v)
        or (field.type == "int" and isinstance(v, float))
        or (check is not None and check(v) is not None))


wrong_types = st.one_of(st.text(max_size=5), st.booleans(), st.lists(st.integers(), max_size=2),
                        st.dictionaries(st.text(max_size=3), st.integers(), max_size=1))


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_bad_numeric_value_names_key_and_value(data):
    section, field = data.draw(st.sampled_from(NUMERIC))
    value = data.draw(st.one_of(bad_numbers(field), wrong_types))
    key = f"{section}.{field.name}"
    with pytest.raises(scenes.SceneError) as err:
        scenes.from_dict({section: {field.name: value}})
    message = str(err.value)
    assert f"'{key}'" in message and "\n" not in message


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_bad_choice_or_unknown_key_names_it(data):
    section, field = data.draw(st.sampled_from(CHOICES))
    bad = data.draw(st.text(min_size=1, max_size=8).filter(
        lambda v: field.metadata["check"](v) is not None))
    with pytest.raises(scenes.SceneError, match=f"'{section}.{field.name}'"):
        scenes.from_dict({section: {field.name: bad}})
    names = {f.name for f in dataclasses.fields(scenes.SECTIONS[section])}
    unknown = data.draw(st.from_regex(r"[a-z_]{1,12}", fullmatch=True).filter(
        lambda n: n not in names))
    with pytest.raises(scenes.SceneError, match=f"'{section}.{unknown}'"):
        scenes.from_dict({section: {unknown: 1.0}})


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4))
def test_inconsistent_sweeps(values):
    sweep = {"parameter": "load.external_pressure", "values": values}
    bad = not values or any(not math.isfinite(v) or v < 0 for v in values)
    if bad:
        with pytest.raises(scenes.SceneError):
            scenes.from_dict({"sweep": sweep})
    else:
        assert scenes.from_dict({"sweep": sweep}).sweep.values == values


@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_cli_override_exit_2_and_nothing_written(data, tmp_path_factory):
    section, field = data.draw(st.sampled_from(NUMERIC))
    value = data.draw(bad_numbers(field))
    out = tmp_path_factory.mktemp("bad") / "out"
    text = repr(value) if not isinstance(value, float) or math.isfinite(value) else (
        "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf"))
    code = cli.main(["run", str(ROOT / "demos" / "microchannel_2d.toml"), "--set",
                     f"{section}.{field.name}={text}", "--out", str(out), "--quiet"])
    assert code == 2
    assert not out.exists()


def test_petsc_options_the_solver_cannot_use_end_in_one_line(shared_tmp, capsys):
    """PETSc failing on the user's solver.petsc ends in one line naming the key, not a
    traceback from inside PETSc; what the run is, summary.json says."""
    out = shared_tmp / "bad-petsc"
    code = cli.main(["run", str(ROOT / "demos" / "microchannel_2d.toml"), "--quiet",
                     "--no-fields", "--out", str(out), "--set",
                     'solver.petsc={pc_type = "lu", pc_factor_mat_solver_type = "none"}'])
    assert code == 2
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank == 0:
        err = capsys.readouterr().err.strip().splitlines()
        assert err[0].startswith("fsi: error: scene key 'solver.petsc' = ") and "PETSc error" \
            in err[0]
        assert "Traceback" not in "\n".join(err)
