"""Robot files stay standard URDF: Pinocchio and yourdfpy load them unchanged."""

from __future__ import annotations

import pinocchio as pin
import pytest

from conftest import PLANAR, STEWART

yourdfpy = pytest.importorskip("yourdfpy")


@pytest.mark.parametrize("path,nv", [(PLANAR, 4), (STEWART, 24)])
def test_pinocchio_loads_unchanged(path, nv):
    model = pin.buildModelFromUrdf(str(path))
    assert model.nv == nv


@pytest.mark.parametrize("path,joints", [(PLANAR, 5), (STEWART, 26)])
def test_yourdfpy_loads_unchanged(path, joints):
    urdf = yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=True)
    assert len(urdf.joint_names) == joints
    assert len(urdf.link_map) > 0


def test_generator_reproduces_committed_file():
    import importlib.util

    spec = importlib.util.spec_from_file_location("generate_stewart", STEWART.parent / "generate_stewart.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.generate() == STEWART.read_text()
