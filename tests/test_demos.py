"""Demo scripts, called small (their full runs are the documented commands)."""

import pytest

from fsi.report.scripts import load_script

from conftest import ROOT


def load_demo(name):
    return load_script(ROOT / "demos" / f"{name}.py")


def test_fig7_pressure_flow(shared_tmp):
    fig7 = load_demo("fig7_pressure_flow")
    r = fig7.main(out=str(shared_tmp / "fig7"), velocities=(0.0, 5e-2), pressures=(0.0, 8e3),
                  coarse=True)
    (q, free), (_, pressed) = r["fsi"]["0"][-1], r["fsi"]["8000"][-1]
    plane = r["rigid"]["plane_poiseuille"][-1][1]
    mortensen = r["rigid"]["mortensen"][-1][1]
    assert q == pytest.approx(5e-2 * 200e-6 * 3e-3)
    # Without external pressure the flow's own pressure bulges the membrane outwards a little:
    # just below the rigid 2D value. Pressed in by 8 kPa the channel narrows: well above.
    assert 0.99 * plane < free < plane
    assert pressed > 1.1 * plane
    assert mortensen > plane  # the side walls of a finite width add resistance
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank == 0:
        assert (shared_tmp / "fig7" / "fig7.png").stat().st_size > 0


def test_fig5a_width(shared_tmp):
    fig5a = load_demo("fig5a_width")
    r = fig5a.main(out=str(shared_tmp / "fig5a"), plane_cells=3, widths=(0.5e-3, 3e-3))
    narrow, wide = (r["three_d_m"][f"{W:g}"] for W in (0.5e-3, 3e-3))
    for k in range(len(r["pressures_Pa"])):
        assert narrow[k] < wide[k] < 1.05 * r["two_d_m"][k]
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank == 0:
        assert (shared_tmp / "fig5a" / "fig5a.png").stat().st_size > 0
