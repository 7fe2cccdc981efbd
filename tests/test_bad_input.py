"""Property-based: any bad value of any scene key ends in one line naming the key and value
(SceneError; exit code 2 from the CLI), never a traceback or a result."""

import dataclasses
import math

import pytest
from hypothesis import HealthCheck, given, settings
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
    traceback from inside PETSc; what the run is, summary.json says. (A solver package PETSc
    lists but was built without passes the check when the scene is read; a name it does not
    list at all is refused there, below.)"""
    from petsc4py import PETSc

    missing = next(p for p in ("mkl_pardiso", "pastix", "strumpack", "essl")
                   if not PETSc.Sys.hasExternalPackage(p))
    out = shared_tmp / "bad-petsc"
    code = cli.main(["run", str(ROOT / "demos" / "microchannel_2d.toml"), "--quiet",
                     "--no-fields", "--out", str(out), "--set",
                     f'solver.petsc={{pc_type = "lu", pc_factor_mat_solver_type = "{missing}"}}'])
    assert code == 2
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank == 0:
        err = capsys.readouterr().err.strip().splitlines()
        assert err[0].startswith("fsi: error: scene key 'solver.petsc' = ") and "PETSc error" \
            in err[0]
        assert "Traceback" not in "\n".join(err)


# -- solver.petsc: refused when the scene is read, naming the option -------------------------
from fsi.scene import petsc as petsc_check  # noqa: E402

TYPE_KEYS = ["ksp_type", "pc_type", "snes_type", "snes_linesearch_type",
             "pc_factor_mat_solver_type", "pc_fieldsplit_type", "fieldsplit_u_pc_type",
             "rows_fieldsplit_mesh_ksp_type", "sub_pc_type"]
NUMBER_KEYS = ["ksp_rtol", "snes_atol", "ksp_max_it", "ksp_gmres_restart",
               "mat_mumps_icntl_14", "rows_fieldsplit_wall_mat_mumps_icntl_14"]


def _not_a_type(key):
    ending = next(e for e in petsc_check.type_choices() if key.endswith(e))
    names = petsc_check.type_choices()[ending][1]
    return st.one_of(st.text(max_size=8).filter(lambda v: v not in names
                                                and v.lower() not in names),
                     st.integers(), st.floats(allow_nan=False), st.booleans())


INTEGER_KEYS = ("ksp_max_it", "ksp_gmres_restart", "mat_mumps_icntl_14",
                "rows_fieldsplit_wall_mat_mumps_icntl_14")


def _reads_as_number(text, key):
    try:
        (int if key in INTEGER_KEYS else float)(text)
        return True
    except ValueError:  # PETSc's own words for a default or a limit
        return text.upper().replace("PETSC_", "") in ("DEFAULT", "DECIDE", "DETERMINE",
                                                      "CURRENT", "UNLIMITED", "INFINITY",
                                                      "-INFINITY")


def _not_a_number(key):
    text = st.text(max_size=8).filter(lambda v: not _reads_as_number(v, key))
    if key in INTEGER_KEYS:
        return st.one_of(text, st.booleans(), st.floats(allow_nan=False))
    return st.one_of(text, st.booleans())


nested = st.one_of(st.dictionaries(st.text(min_size=1, max_size=3), st.integers(), min_size=1,
                                   max_size=2),
                   st.lists(st.integers(), max_size=2), st.just(float("nan")))


@st.composite
def bad_petsc_option(draw):
    """(key, value) solver.petsc must refuse: a type PETSc does not have, a number it cannot
    read, a nested table or list, or a key PETSc's database cannot hold."""
    kind = draw(st.sampled_from(["type", "number", "nested", "key"]))
    if kind == "type":
        key = draw(st.sampled_from(TYPE_KEYS))
        return key, draw(_not_a_type(key))
    if kind == "number":
        key = draw(st.sampled_from(NUMBER_KEYS))
        return key, draw(_not_a_number(key))
    if kind == "nested":
        return draw(st.sampled_from(TYPE_KEYS + NUMBER_KEYS + ["snes_monitor"])), draw(nested)
    good = draw(st.sampled_from(TYPE_KEYS + NUMBER_KEYS))
    return draw(st.sampled_from([f"-{good}", f"{good} ", f"{good}=1", ""])), "1"


@settings(max_examples=150, deadline=None)
@given(bad_petsc_option())
def test_bad_petsc_option_names_the_key_and_option(option):
    key, value = option
    with pytest.raises(scenes.SceneError) as err:
        scenes.from_dict({"solver": {"petsc": {"ksp_rtol": 1e-8, key: value}}})
    message = str(err.value)
    assert message.startswith("scene key 'solver.petsc' = ") and "\n" not in message
    assert repr(key) in message


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_petsc_types_and_numbers_it_reads_are_accepted(data):
    key = data.draw(st.sampled_from(TYPE_KEYS))
    ending = next(e for e in petsc_check.type_choices() if key.endswith(e))
    value = data.draw(st.sampled_from(petsc_check.type_choices()[ending][1]))
    number = data.draw(st.one_of(st.floats(1e-300, 1.0), st.integers(0, 10**6)))
    table = {key: value, "ksp_rtol": number, "ksp_max_it": data.draw(st.integers(0, 10**6))}
    assert scenes.from_dict({"solver": {"petsc": table}}).solver.petsc == table


def test_every_line_search_listed_is_petscs():
    """petsc4py 3.22 has no SNESLineSearch type list, so solver.petsc's is written out
    (fsi.scene.petsc): PETSc sets up every one of them and refuses a name outside it."""
    from petsc4py import PETSc

    opts = PETSc.Options()
    for name in petsc_check.LINE_SEARCHES + ("bogus",):
        opts["fsitest_snes_linesearch_type"] = name
        snes = PETSc.SNES().create(PETSc.COMM_SELF)
        snes.setOptionsPrefix("fsitest_")
        try:
            snes.setFromOptions()
            accepted = True
        except PETSc.Error:
            accepted = False
        finally:
            opts.delValue("fsitest_snes_linesearch_type")
            snes.destroy()
        assert accepted == (name != "bogus"), name


# -- sizes: refused before anything is meshed ------------------------------------------------
# (scene, key, a value from which no machine holds the mesh or its solve: the estimates there
# are above a petabyte, or finer than double precision resolves)
SIZE_KEYS = [
    ("microchannel_2d.toml", "mesh.refinement", 12),
    ("microchannel_2d.toml", "mesh.membrane_cells", 10**8),
    ("microchannel_2d.toml", "mesh.fluid_cells", 10**6),
    ("microchannel_2d.toml", "mesh.corner_factor", 1e13),
    ("channel_3d.toml", "mesh.plane_cells", 10**5),
    ("channel_3d.toml", "mesh.fluid_cells", 10**9),
    ("channel_3d.toml", "mesh.refinement", 9),
    ("membrane_3d.toml", "mesh.plane_cells", 10**6),
    ("membrane_3d.toml", "mesh.membrane_cells", 10**11),
    ("turek_fsi1.toml", "mesh.membrane_cells", 10**8),
    ("couette_layer.toml", "mesh.refinement", 14),
]


@pytest.fixture
def no_meshing(monkeypatch):
    """Every geometry builder starts its gmsh session with gmsh.model.add: a refusal has to
    come before it."""
    import gmsh

    def meshing(*args):
        raise AssertionError("gmsh was started for a scene that has to be refused")

    monkeypatch.setattr(gmsh.model, "add", meshing)


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_a_mesh_too_large_is_refused_naming_the_key(data, no_meshing):
    from fsi.devices import device_for
    from fsi.run import load_scene

    demo, key, least = data.draw(st.sampled_from(SIZE_KEYS))
    value = data.draw(st.floats(least, least * 1e6) if isinstance(least, float) else
                      st.integers(least, least * 4))
    for solving in (True, False):  # fsi run, and fsi mesh (the mesh alone)
        with pytest.raises(scenes.SceneError) as err:
            if solving:
                load_scene(ROOT / "demos" / demo, [f"{key}={value!r}"])
            else:
                device_for(scenes.load(ROOT / "demos" / demo, [f"{key}={value!r}"]), False)
        message = str(err.value)
        assert f"'{key}' = {value!r}" in message and "\n" not in message


def test_a_sweep_to_a_mesh_too_large_is_refused_at_once(no_meshing):
    from fsi.run import load_scene

    with pytest.raises(scenes.SceneError, match=r"'sweep.values' = \[0.0, 1.0, 12.0\] "
                                                r"\(mesh.refinement = 12\)"):
        load_scene(ROOT / "demos" / "microchannel_2d.toml",
                   ["sweep.parameter=mesh.refinement", "sweep.values=[0, 1, 12]"])


@pytest.mark.parametrize("override", ["mesh.refinement=12", 'solver.petsc={ksp_type="bogus"}'])
@pytest.mark.parametrize("command", ["run", "mesh"])
def test_cli_refuses_in_one_line_before_meshing(override, command, no_meshing, capsys,
                                                shared_tmp):
    out = shared_tmp / f"never-{command}"
    code = cli.main([command, str(ROOT / "demos" / "microchannel_2d.toml"), "--set", override,
                     "--out", str(out)])
    assert code == 2  # fsi mesh too: solver.petsc is checked when the scene is read
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank == 0:
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("fsi: error: scene key ")
        key = override.split("=")[0]
        assert f"'{key}'" in err[0]
        if "bogus" in override:
            assert "'ksp_type' = 'bogus' is not a KSP type" in err[0] and "gmres" in err[0]
    assert not out.exists()
