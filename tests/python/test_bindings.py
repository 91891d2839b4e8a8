"""The bindings' contract: shapes, dtypes, keyword arguments, views vs copies, errors.
The numerics are tested once, in C++ (tests/cpp)."""

import gc
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import msmpy
from msmpy import _core


def test_mesh_arrays_are_read_only_views_that_outlive_the_python_reference():
    mesh = msmpy.make_block((0.1, 0.1, 0.05), 100)
    nodes, springs, tets = mesh.nodes, mesh.springs, mesh.tetrahedra
    assert nodes.shape == (mesh.num_nodes, 3) and nodes.dtype == np.float64
    assert springs.shape == (mesh.num_springs, 2) and springs.dtype == np.int32
    assert tets.shape[1] == 4 and mesh.triangles.shape[1] == 3
    assert not nodes.flags.writeable
    with pytest.raises(ValueError):
        nodes[0, 0] = 1.0
    del mesh
    gc.collect()
    assert np.isclose(nodes[:, 0].max(), 0.1)  # still valid: the view keeps the mesh alive


def test_builders_take_keywords_and_planar_meshes_lie_in_z0():
    disc = msmpy.make_disc(radius=0.1, approx_nodes=256)
    assert disc.dim == 2 and disc.num_nodes == 256
    assert np.all(disc.nodes[:, 2] == 0) and disc.contour.shape[1] == 2
    chain = msmpy.make_chain(num_nodes=5, length=0.4)
    assert chain.dim == 1 and chain.surface_nodes == [0, 4]
    m = msmpy.mesh_from_triangles(disc.nodes[:, :2], disc.triangles)
    assert m.num_springs == disc.num_springs


def test_bad_meshes_raise_value_error_with_the_cpp_message():
    nodes = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])
    nodes5 = np.vstack([nodes, [1, 1, 1.0]])
    with pytest.raises(ValueError, match=r"mixed orientations: 1 of 2 tetrahedra"):
        msmpy.mesh_from_tetrahedra(nodes5, np.array([[0, 1, 2, 3], [1, 3, 2, 4]]))
    with pytest.raises(ValueError, match=r"tetrahedron 0 .* is flat"):
        msmpy.mesh_from_tetrahedra(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]]), np.array([[0, 1, 2, 3]]))
    with pytest.raises(ValueError, match=r"tetrahedra: expected shape \(N, 4\), got \(1, 3\)"):
        msmpy.mesh_from_tetrahedra(nodes, np.array([[0, 1, 2]]))


def test_params_keywords_defaults_and_unknown_names():
    p = msmpy.ModelParams(dt=1e-3, damping=0.2, stiffness=(10, 11, 12))
    assert p.dt == 1e-3 and p.damping == 0.2 and list(p.stiffness) == [10, 11, 12]
    assert msmpy.ModelParams().mass == pytest.approx(0.35e-3)
    assert msmpy.ModelParams.thesis_dense().stiffness[0] == 8
    with pytest.raises(AttributeError):
        msmpy.ModelParams(stifness=3)
    p.table = msmpy.TablePlane(height=0.0, friction=0.3)
    assert p.table.friction == 0.3


def test_unstable_dt_is_refused_naming_dt():
    mesh = msmpy.make_block((0.125, 0.125, 0.0625), 1542)
    with pytest.raises(ValueError, match=r"params\.dt = 0\.0015 .* largest stable dt"):
        msmpy.Model(mesh, msmpy.ModelParams.thesis_dense())
    rep = msmpy.analyse_stability(mesh, msmpy.ModelParams.thesis_dense())
    assert not rep.stable and rep.max_stable_dt < 1.5e-3


def test_data_views_follow_the_state_and_set_state_copies(block, u3):
    model, _ = block
    data = msmpy.Data(model)
    x = data.x
    assert x.shape == (model.num_nodes, 3) and not x.flags.writeable
    before = x.copy()
    msmpy.advance(model, data, u3, n=10)
    assert not np.array_equal(x, before)  # a view: it moved with the state
    assert data.steps == 10 and data.time == pytest.approx(10 * model.dt)
    assert msmpy.velocities(model, data).shape == (model.num_nodes, 3)
    assert msmpy.reaction_forces(model, data).shape == (3, 3)
    snapshot = data.copy()
    msmpy.step(model, data, u3)
    assert snapshot.steps == 10  # an independent copy
    mine = before.copy()
    data.set_state(mine, mine)
    mine[:] = 0
    assert np.array_equal(data.x, before)


def test_tool_velocity_errors_name_the_argument(block):
    model, _ = block
    data = msmpy.Data(model)
    with pytest.raises(ValueError, match=re.escape("u (tool velocities, m/s): expected shape (3, 3), got (2, 3)")):
        msmpy.step(model, data, np.zeros((2, 3)))
    bad = np.zeros((3, 3))
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match="tool 1 .* not finite"):
        msmpy.step(model, data, bad)
    with pytest.raises(ValueError, match=r"external_force: expected shape"):
        data.set_external_force(np.zeros((3, 3)))


def test_divergence_is_a_runtime_error_and_keeps_the_state():
    mesh = msmpy.make_block((0.05, 0.05, 0.025), 60)
    model = msmpy.Model(mesh, msmpy.ModelParams(max_stretch=1.5), [0])
    data = msmpy.Data(model)
    assert issubclass(msmpy.DivergenceError, RuntimeError)
    with pytest.raises(msmpy.DivergenceError, match="max_stretch"):
        msmpy.advance(model, data, np.array([[-5.0, 0, 0]]), 200)
    assert np.all(np.isfinite(data.x))


def test_jacobian_shapes_options_and_diagnostics(block, u3):
    model, feats = block
    data = msmpy.Data(model)
    msmpy.advance(model, data, u3, 40)
    opts = msmpy.JacobianOptions(rho=20, num_threads=2)
    J = msmpy.jacobian_tangent(model, data, feats, options=opts)
    assert J.A.shape == (6, 9) and J.b.shape == (6,) and J.A.dtype == np.float64
    F = msmpy.jacobian_finite_difference(model, data, feats, msmpy.JacobianOptions(rho=20))
    assert np.allclose(J.A, F.A, rtol=0, atol=1e-8)
    d = msmpy.diagnose(J.A)
    assert d.rank == 6 and d.singular_values.shape == (6,)
    with pytest.raises(ValueError, match=r"nodes of interest\[1\] = node 99999"):
        msmpy.jacobian_tangent(model, data, [0, 99999])


def test_planar_jacobian_is_2q_by_2m():
    disc = msmpy.make_disc(0.1, 100)
    tools = [msmpy.nearest_node(disc, p) for p in [(0.1, 0, 0), (-0.1, 0, 0)]]
    model = msmpy.Model(disc, msmpy.ModelParams(), tools)
    J = msmpy.jacobian_tangent(model, msmpy.Data(model), [0, 10, 20])
    assert J.A.shape == (6, 4)
    with pytest.raises(ValueError, match="non-zero z velocity"):
        msmpy.step(model, msmpy.Data(model), np.array([[0, 0, 1.0], [0, 0, 0]]))


def test_quasi_static_jacobian_is_the_long_prediction_limit():
    chain = msmpy.make_chain(8, 0.07)
    model = msmpy.Model(chain, msmpy.ModelParams(), [0, 7])
    data = msmpy.Data(model)
    qs = msmpy.jacobian_quasi_static(model, data, [2, 5])
    assert qs.shape == (2, 2)
    # on a chain at rest, node i follows the tools linearly: (7 - i) / 7 and i / 7
    assert np.allclose(qs, [[5 / 7, 2 / 7], [2 / 7, 5 / 7]], atol=1e-7)
    long = msmpy.jacobian_tangent(model, data, [2, 5], msmpy.JacobianOptions(rho=4000, locality=False))
    assert np.allclose(long.A, qs, atol=1e-5)
    assert msmpy.PAOptions(quasi_static=True).quasi_static
    with pytest.raises(ValueError, match="jacobian_quasi_static: node 8"):
        msmpy.jacobian_quasi_static(model, data, [8])


def test_table_contacts_from_python():
    mesh = msmpy.make_block((0.125, 0.125, 0.0625), 200)
    tools = [msmpy.nearest_node(mesh, p) for p in [(0, 0, 0.0625), (0.125, 0.125, 0.0625)]]
    params = msmpy.ModelParams()
    params.gravity = np.array([0, 0, -9.81])
    params.table = msmpy.TablePlane(height=0.0, friction=0.5)
    model = msmpy.Model(mesh, params, tools)
    data = msmpy.Data(model)
    msmpy.advance(model, data, np.zeros((2, 3)), 3000)
    touching = np.array(msmpy.resting_on_table(model, data.x))
    bearing = msmpy.TableContact.bearing()
    assert touching.sum() > 10 and bearing.band == 5e-4 and bearing.load == 3.0
    hover = data.x + np.array([0, 0, 2e-4])
    assert not any(msmpy.resting_on_table(model, hover))
    held = np.array(msmpy.resting_on_table(model, hover, bearing))
    assert held.sum() > 10 and not (held & ~touching).any()
    nodes = [msmpy.nearest_node(mesh, (0.06, 0.06, 0.0625))]
    assert msmpy.jacobian_quasi_static(model, data, nodes, contact=bearing).shape == (3, 6)
    assert msmpy.PAOptions().table_contact.load == msmpy.TableContact.touching().load
    with pytest.raises(ValueError, match="resting_on_table: band"):
        bad = msmpy.TableContact()
        bad.band = -1.0
        msmpy.resting_on_table(model, data.x, bad)


def test_tangent_object_keeps_its_model_alive(block):
    model, feats = block
    data = msmpy.Data(model)
    tj = msmpy.TangentJacobian(model, feats)
    del model
    gc.collect()
    assert tj.compute(data).A.shape == (6, 9)
    assert 0 < tj.work_fraction <= 1


def test_recursion_from_python(block, u3):
    model, feats = block
    data = msmpy.Data(model)
    rec = msmpy.PropagationRecursion(model, data, feats, rho=20)
    rec.advance(data, u3)
    assert rec.steps == 20 and rec.gamma(feats[0], 0, 0).shape == (3, 3)
    assert rec.compute(data).A.shape == (6, 9)


def test_the_stubs_are_generated_from_the_current_module(tmp_path):
    """_core.pyi is pybind11-stubgen's output for the module as built (scripts/gen_stubs.sh):
    the docstrings are written once, in the C++ bindings."""
    subprocess.run(
        [sys.executable, "-m", "pybind11_stubgen", "msmpy._core", "-o", str(tmp_path), "--numpy-array-use-type-var"],
        check=True,
        capture_output=True,
        text=True,
    )
    fresh = (tmp_path / "msmpy" / "_core.pyi").read_text()
    committed = (Path(__file__).resolve().parents[2] / "python" / "msmpy" / "_core.pyi").read_text()
    assert fresh == committed, "python/msmpy/_core.pyi is stale: run scripts/gen_stubs.sh"
    declared = set(re.findall(r"^(?:class|def) (\w+)", committed, flags=re.M))
    public = {n for n in dir(_core) if not n.startswith("_")}
    assert public - declared == set(), "names without a stub"


def test_help_shows_the_cpp_docstrings():
    assert "(3.70)" in msmpy.ProposedController.__doc__
    assert "acquire" in msmpy.Sensor.__doc__


def test_build_info_lists_every_component_compiled_in():
    """The build's components as build_info lists them (scripts/setup.sh fails when one it asks
    for is missing): each registered stage's library is listed, so the list cannot leave out
    what is compiled and registered (issue 29: it printed "(tetgen, openmp)" with ViSP and PCL in)."""
    info = msmpy.build_info()
    have = info[info.index("(") + 1 : info.rindex(")")].split(", ")
    assert {"core", "cell", "proxsuite"} <= set(have), info
    assert ("mpc" in msmpy.registered_types("controller")) == ("proxsuite" in have)
    assert ("image_markers" in msmpy.registered_types("perception")) == ("visp" in have), info
    assert ("cloud" in msmpy.registered_types("perception")) == ("pcl" in have), info


def test_every_binding_sits_in_the_submodule_of_its_stage():
    """msmpy.<stage> holds the bindings of cpp/bindings/<stage>_py.cpp (as _core recorded them
    while binding): each public binding in exactly one stage, the same object as its flat name."""
    import importlib

    import msmpy._core as core

    stages = msmpy.stages()
    listed = [name for names in stages.values() for name in names]
    assert len(listed) == len(set(listed)), "a binding in two stages"
    assert set(listed) == {n for n in dir(core) if not n.startswith("_")}, "a binding in no stage"
    for stage, names in stages.items():
        module = importlib.import_module(f"msmpy.{stage}")
        assert all(getattr(module, n) is getattr(msmpy, n) for n in names), stage
    assert {"Model", "ModelTwin"} <= set(stages["model"]) and "ProposedController" in stages["controller"]
    assert "SafetyFilter" in stages["safety"] and "Robot" in stages["robots"] and "Sensor" in stages["sensor"]
    from msmpy.controller import ProposedController

    assert ProposedController is msmpy.ProposedController


def test_options_attributes_carry_their_keys_doc_unit_and_range(block):
    """The options' attributes come from their C++ keys() (msm/core/keys.hpp): one doc for
    the YAML reference, the docstring and the stage's own check."""
    assert msmpy.PAOptions.gain.__doc__.startswith("lambda of (3.70)") and "(1/s, > 0)" in msmpy.PAOptions.gain.__doc__
    assert "in [1, 200]" in msmpy.MpcOptions.horizon.__doc__
    assert "m/s^2" in msmpy.SafetyOptions.max_acceleration.__doc__
    run = msmpy.RunOptions(realtime=True, max_plant_cost=60.0)  # RunOptions' keys, all bound by keys()
    assert run.realtime and run.max_plant_cost == 60.0
    reference = _core.config_reference()
    assert "| `controller.gain` | number | 1/s | > 0 |" in reference
    assert "lambda of (3.70) (and of the estimators)" in reference
    model, feats = block
    with pytest.raises(ValueError, match=r"PAOptions: gain must be finite and > 0, got -1"):
        msmpy.ProposedController(model, msmpy.PointFeature(3, feats), options=msmpy.PAOptions(gain=-1))
