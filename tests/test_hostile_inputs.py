"""Hostile and malformed inputs, table-driven: every case runs the command in a process of its own with
bounded memory and time (forked from an interpreter that imported pmsing once; a sample of cases is
run again by the real ``python -m pmsing`` and must give the same results), and must end with the
expected exit status, at most one line on stderr naming the cause (the usage line too where the
command line's shape is wrong), no traceback, no secret in anything pmsing printed or wrote, and no
output file left behind.

Classes covered: robot files (mesh references escaping their directory, Collada textures, size and
structure bombs, non-physical inertias and limits, unsupported versions, example-robot-data names),
path files (YAML alias bombs, expression blow-ups, cusps between samples, huge literals, bad knots),
trajectory and segment files (deep nesting, another path's trajectory, wrong range), MJCF and SDF files
(external entities, entity bombs, body bombs, meshes and includes outside, huge or NaN numbers), robot
specs, Gepetto layouts and study files (YAML aliases, escapes, huge grids, a robot that is no robot), numeric options
(zero, negative, NaN, infinite, overflowing, too large), and output files (missing directories,
directories as files).
"""

from __future__ import annotations

import dataclasses
import json
import os
import pathlib
import resource
import subprocess
import sys
import time

import pytest

from conftest import PLANAR, ROOT

SECRET = "TOP-SECRET-7f3a9c"
#: Address space (bytes) and wall time each command may use.
MEMORY_LIMIT = 3 << 30
TIME_LIMIT = 60.0

SPHERE = '<geometry><sphere radius="0.045"/></geometry>'
STL = f"solid {SECRET}\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.01 0 0\nvertex 0 0.01 0\nendloop\n" \
      f"endfacet\nendsolid {SECRET}\n"
DAE = """<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <library_images><image id="tex"><init_from>{texture}</init_from></image></library_images>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 0.01 0 0 0 0.01 0</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""


@dataclasses.dataclass
class Case:
    name: str
    args: list[str]
    status: int
    fragment: str  # must appear in the one stderr line
    outputs: tuple[str, ...] = ()  # files that must not exist afterwards
    usage: bool = False  # a usage line may precede the error line


def _chain_urdf(joints: int) -> str:
    links = "".join(f'<link name="l{i}"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" '
                    f'iyz="0" izz="0.01"/></inertial></link>' for i in range(joints + 1))
    chain = "".join(f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
                    f'<origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/>'
                    f'</joint>' for i in range(joints))
    return f'<?xml version="1.0"?><robot name="chain">{links}{chain}<pmsing version="1"><task type="joints"/>' \
           f'<actuator joint="j0" min="-1" max="1"/></pmsing></robot>'


def build_inputs(folder: pathlib.Path) -> dict[str, pathlib.Path]:
    """Write every hostile input into ``folder``; returns name → path."""
    robot_dir = folder / "robot"
    robot_dir.mkdir()
    (folder / "secret.stl").write_text(STL)
    (folder / "secret.png").write_text(SECRET)
    (robot_dir / "meshes").mkdir()
    (robot_dir / "meshes" / "ok.stl").write_text(STL.replace(SECRET, "triangle"))
    (robot_dir / "meshes" / "inside.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    (robot_dir / "meshes" / "evil.dae").write_text(DAE.format(texture=str(folder / "secret.png")))
    (robot_dir / "meshes" / "escape.dae").write_text(DAE.format(texture="../../secret.png"))
    (robot_dir / "meshes" / "fine.dae").write_text(DAE.format(texture="inside.png"))
    (robot_dir / "meshes" / "garbage.dae").write_text("garbage, not XML")
    (robot_dir / "meshes" / "xxe.dae").write_text(
        f'<?xml version="1.0"?>\n<!DOCTYPE c [<!ENTITY x SYSTEM "file://{folder / "secret.png"}">]>\n'
        + DAE.format(texture="inside.png").split("?>", 1)[1].replace('id="g"', 'id="&x;"'))
    text = PLANAR.read_text()
    files: dict[str, pathlib.Path] = {}

    def robot(name: str, old: str, new: str) -> None:
        assert old in text, old
        files[name] = robot_dir / f"{name}.urdf"
        files[name].write_text(text.replace(old, new, 1))

    def mesh(name: str, filename: str) -> None:
        robot(name, SPHERE, f'<geometry><mesh filename="{filename}"/></geometry>')

    mesh("mesh_absolute", str(folder / "secret.stl"))
    mesh("mesh_file_url", f"file://{folder / 'secret.stl'}")
    mesh("mesh_dotdot", "../secret.stl")
    mesh("mesh_http", "http://127.0.0.1:9/secret.stl")
    mesh("mesh_package_escape", "package://robot/../secret.stl")
    mesh("mesh_unknown_package", "package://nowhere/meshes/ok.stl")
    mesh("mesh_type", "meshes/ok.txt")
    mesh("mesh_ok", "meshes/ok.stl")
    mesh("dae_absolute_texture", "meshes/evil.dae")
    mesh("dae_escaping_texture", "meshes/escape.dae")
    mesh("dae_ok", "meshes/fine.dae")
    mesh("dae_garbage", "meshes/garbage.dae")
    mesh("dae_xxe", "meshes/xxe.dae")
    (robot_dir / "meshes" / "link.stl").symlink_to(folder / "secret.stl")
    mesh("mesh_symlink_out", "meshes/link.stl")
    robot("urdf_texture", '<material name="housing"><color rgba="0.25 0.35 0.6 1"/></material>',
          f'<material name="housing"><texture filename="{folder / "secret.png"}"/></material>')
    robot("mesh_scale_zero", SPHERE, '<geometry><mesh filename="meshes/ok.stl" scale="0 0 0"/></geometry>')
    robot("box_inf", SPHERE, '<geometry><box size="1e400 1 1"/></geometry>')
    robot("gravity_huge", '<gravity xyz="2 -8 0"/>', '<gravity xyz="2 -8e300 0"/>')
    robot("force_huge", 'max="2100"', 'max="1e300"')
    robot("mass_word", '<mass value="5.0"/>', '<mass value="five"/>')
    robot("mass_negative", '<mass value="5.0"/>', '<mass value="-5.0"/>')
    robot("mass_huge", '<mass value="5.0"/>', '<mass value="1e308"/>')
    robot("inertia_indefinite", 'ixx="0.0005" ixy="0" ixz="0" iyy="0.051"', 'ixx="-0.0005" ixy="0" ixz="0" iyy="0.051"')
    robot("inertia_triangle", 'ixx="0.0005" ixy="0" ixz="0" iyy="0.051" iyz="0" izz="0.051"',
          'ixx="0.0005" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.051"')
    robot("origin_nan", '<origin xyz="0.15 0 0"/>', '<origin xyz="nan 0 0"/>')
    robot("version_2", '<pmsing version="1">', '<pmsing version="2">')
    lower = text[text.index('<limit lower="'):].split('"')[1]
    robot("limits_reversed", f'<limit lower="{lower}"', '<limit lower="9"')
    files["chain_1000"] = robot_dir / "chain_1000.urdf"
    files["chain_1000"].write_text(_chain_urdf(1000))
    files["chain_5000"] = robot_dir / "chain_5000.urdf"
    files["chain_5000"].write_text(_chain_urdf(5000))
    files["padded"] = robot_dir / "padded.urdf"
    files["padded"].write_text(text.replace("<robot ", "<!--" + "x" * (1 << 20) + "-->\n<robot ", 1))
    secret_xml = folder / "secret.txt"
    secret_xml.write_text(SECRET)
    files["xxe"] = robot_dir / "xxe.urdf"
    files["xxe"].write_text(f'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY leak SYSTEM "file://{secret_xml}">]>\n'
                            + text.split("?>", 1)[1].replace('<robot name="planar_2rpr">', '<robot name="&leak;">'))

    paths = folder / "paths"
    paths.mkdir()
    bomb = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for k in "bcdefghi":
        previous = chr(ord(k) - 1)
        bomb.append(f"{k}: &{k} [*{previous},*{previous},*{previous},*{previous},*{previous},*{previous},*{previous},"
                    f"*{previous},*{previous}]")
    (paths / "alias_bomb.yaml").write_text("type: spline\n" + "\n".join(bomb) + "\nwaypoints: *i\n")
    nested = "s"
    for _ in range(24):
        nested = f"({nested})^s"
    (paths / "power_tower.yaml").write_text(
        f'type: expressions\npieces:\n  - s: [1, 2]\n    x: ["0.5 + 0.01*{nested}", "0.1"]\n')
    many = "".join(f'  - s: [{k}, {k + 1}]\n    x: ["0.5 + 0.001*(s-{k})^s^s^s^s", "0.1 + 0.001*s"]\n'
                   for k in range(1001))
    (paths / "many_pieces.yaml").write_text("type: expressions\npieces:\n" + many)
    (paths / "cusp.yaml").write_text(
        'type: expressions\npieces:\n  - s: [0.1, 3]\n    x: ["0.5 + 0.05*cos(s)^3", "0.1 + 0.05*sin(s)^3"]\n')
    (paths / "huge_literal.yaml").write_text(
        f'type: expressions\npieces:\n  - s: [0, 1]\n    x: ["0.5 + {"9" * 401}*s", "0.1"]\n')
    (paths / "knots_words.yaml").write_text("type: spline\nknots: [a, b, c]\nwaypoints: [[0.5, 0.1], [0.52, 0.1], [0.54, 0.12]]\n")
    (paths / "python_object.yaml").write_text("type: !!python/object/apply:os.system ['echo pwned']\n")
    (paths / "deep.yaml").write_text("type: spline\nwaypoints: " + "[" * 5000 + "]" * 5000 + "\n")
    (paths / "not_yaml.yaml").write_text("type: [unclosed\n")

    trajectories = folder / "trajectories"
    trajectories.mkdir()
    (trajectories / "deep.json").write_text("[" * 100_000 + "]" * 100_000)
    (trajectories / "nan.json").write_text('{"s": [-2, 5], "sdot": [0, NaN], "sddot": [0, 0]}')
    (trajectories / "words.json").write_text('{"s": ["a", "b"], "sdot": [0, 0], "sddot": [0, 0]}')
    s_nodes = [-2 + 7 * k / 49 for k in range(50)]
    (trajectories / "glacial.json").write_text(json.dumps({"s": s_nodes, "sdot": [0] + [1e-9] * 48 + [0],
                                                           "sddot": [0] * 50, "path": "thesis:2"}))
    # 91 s: within the simulations' 600 s at 1 kHz, beyond the step budget at 20 kHz (30 s).
    (trajectories / "slow.json").write_text(json.dumps({"s": s_nodes, "sdot": [0] + [0.1] * 48 + [0],
                                                        "sddot": [0] * 50, "path": "thesis:2"}))
    (trajectories / "segments_empty.json").write_text("[]")
    (trajectories / "segments_bad.json").write_text('[["F", "x", 0, 50]]')
    (trajectories / "segments_outside.json").write_text('[["F", -2, 0, 100], ["B", 100, 0, 0]]')
    _format_inputs(folder, files)
    return files


def _format_inputs(folder: pathlib.Path, files: dict[str, pathlib.Path]) -> None:
    """Robots in MJCF, SDF, spec YAML and the Gepetto layout, and study files, made hostile."""
    formats = folder / "formats"
    formats.mkdir()
    mjcf = (ROOT / "robots" / "five_bar.xml").read_text()
    sdf = (ROOT / "robots" / "planar_3rrr.sdf").read_text()
    entity = f'<!DOCTYPE r [<!ENTITY x SYSTEM "file://{folder / "secret.png"}">]>\n'
    laughs = '<!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">' + "".join(
        f'<!ENTITY {chr(98 + k)} "{("&" + chr(97 + k) + ";") * 10}">' for k in range(8)) + "]>\n"
    bodies = "".join(f'<body name="b{k}"><joint name="j{k}"/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body>'
                     for k in range(5000))
    variants = {
        "mjcf_xxe": ("five_bar.xml", entity + mjcf.replace('<mujoco model="five_bar">', '<mujoco model="&x;">')),
        "mjcf_laughs": ("five_bar.xml", laughs + mjcf.replace('<mujoco model="five_bar">', '<mujoco model="&i;">')),
        "mjcf_bodies": ("five_bar.xml", mjcf.replace("<worldbody>", "<worldbody>" + bodies)),
        "mjcf_mesh_absolute": ("five_bar.xml", mjcf.replace("<worldbody>", f'<asset><mesh name="m" file="{folder / "secret.stl"}"/>'
                                                                             "</asset><worldbody>")),
        "mjcf_mesh_escape": ("five_bar.xml", mjcf.replace("<worldbody>", '<asset><mesh name="m" file="../../secret.stl"/>'
                                                                           "</asset><worldbody>")),
        "mjcf_include": ("five_bar.xml", mjcf.replace("<worldbody>", f'<include file="{folder / "secret.stl"}"/><worldbody>')),
        "mjcf_gravity_huge": ("five_bar.xml", mjcf.replace('gravity="0 -9.81 0"', 'gravity="0 -1e300 0"')),
        "sdf_xxe": ("planar_3rrr.sdf", sdf.replace('<sdf version="1.7">', entity + '<sdf version="1.7">', 1)
                    .replace('<?xml version="1.0"?>\n', "", 1).replace('name="planar_3rrr"', 'name="&x;"')),
        "sdf_mass_nan": ("planar_3rrr.sdf", sdf.replace("<mass>2.0</mass>", "<mass>nan</mass>", 1)),
    }
    for name, (base, text) in variants.items():
        folder_k = formats / name
        folder_k.mkdir()
        files[name] = folder_k / base
        files[name].write_text(text)
    spec_dir = formats / "spec"
    spec_dir.mkdir()
    files["spec_aliases"] = spec_dir / "aliases.yaml"
    files["spec_aliases"].write_text("model: m.urdf\ntask: &t ee:x,y\nclosures: [*t, *t]\n")
    files["spec_model_escape"] = spec_dir / "escape.yaml"
    files["spec_model_escape"].write_text(f"model: ../../{(folder / 'secret.stl').name}\ntask: ee:x,y\n")
    layout = formats / "layout"
    layout.mkdir()
    (layout / "robot.urdf").write_text((ROOT / "robots" / "five_bar_gepetto" / "robot.urdf").read_text())
    (layout / "robot.yaml").write_text("a: &a [1, 1, 1, 1, 1, 1, 1, 1]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a]\n"
                                       "closed_loop: [*b, *b]\n")
    files["gepetto_aliases"] = layout
    study = f"name: s\nrobot: {PLANAR}\npaths:\n  family: line\n  point_x: {{linspace: [0.4, 0.6, 1000000000]}}\n" \
            "  point_y: 0.0\n  angle_deg: 90\n  length: 0.1\n"
    files["study_huge"] = formats / "huge.yaml"
    files["study_huge"].write_text(study)
    files["study_aliases"] = formats / "aliases.yaml"
    files["study_aliases"].write_text(f"name: &n s\nrobot: {PLANAR}\ncompute: *n\n")
    files["study_robot_secret"] = formats / "secret_robot.yaml"
    files["study_robot_secret"].write_text(f"robot: {folder / 'secret.stl'}\npaths: {{family: file, files: [thesis:2]}}\n")
    # Uncertainty sets and robust, generator and spline studies (0.3).
    files["set_aliases"] = formats / "set_aliases.yaml"
    files["set_aliases"].write_text("mass_scale: &k [1.0, 1.2]\nderating: *k\n")
    files["set_python"] = formats / "set_python.yaml"
    files["set_python"].write_text("mass_scale: !!python/object/apply:os.system ['touch pwned']\n")
    files["set_huge"] = formats / "set_huge.yaml"
    files["set_huge"].write_text("mass_scale: [1, 1.1]\n" + "# padding\n" * 40000)
    files["set_nan"] = formats / "set_nan.yaml"
    files["set_nan"].write_text("mass_scale: [1.0, .nan]\n")
    files["set_negative_damping"] = formats / "set_damping.yaml"
    files["set_negative_damping"].write_text("damping: {revolute: [-5, 1]}\n")
    files["set_payload_huge"] = formats / "set_payload.yaml"
    files["set_payload_huge"].write_text("payload: {mass: [0, 1.0e+12]}\n")
    files["study_set_escape"] = formats / "set_escape.yaml"
    files["study_set_escape"].write_text(f"robot: {PLANAR}\ncompute: robust\nuncertainty: ../secret.stl\n"
                                         "paths: {family: file, files: [thesis:2]}\n")
    files["study_generator_code"] = formats / "generator.yaml"
    files["study_generator_code"].write_text("robot: {generator: ../../evil.py, base_radius: 0.5}\n"
                                             "paths: {family: file, files: [thesis:2]}\n")
    files["study_generator_range"] = formats / "generator_range.yaml"
    files["study_generator_range"].write_text("robot: {generator: stewart, base_radius: 1e9}\n"
                                              "paths: {family: file, files: [thesis:2]}\n")
    files["study_splines_huge"] = formats / "splines.yaml"
    files["study_splines_huge"].write_text(f"robot: {PLANAR}\npaths: {{family: spline, count: 1000000000, "
                                           "low: [0.4, -0.1], high: [0.6, 0.1]}\n")
    files["study_path_escape"] = formats / "path_escape.yaml"
    files["study_path_escape"].write_text(f"robot: {PLANAR}\npaths: {{family: file, files: [../secret.stl]}}\n")
    (formats / "sim_set.yaml").write_text("mass_scale: [1.0, 1.1]\n")
    files["study_simulate_members"] = formats / "simulate_members.yaml"
    files["study_simulate_members"].write_text(f"robot: {PLANAR}\ncompute: simulate\nuncertainty: sim_set.yaml\n"
                                               "members: 1000000\npaths: {family: file, files: [thesis:2]}\n")
    files["study_simulate_python_set"] = formats / "simulate_python.yaml"
    files["study_simulate_python_set"].write_text(f"robot: {PLANAR}\ncompute: simulate\nuncertainty: set_python.yaml\n"
                                                  "paths: {family: file, files: [thesis:2]}\n")
    files["study_random_infinite"] = formats / "random_infinite.yaml"
    files["study_random_infinite"].write_text(f"robot: {PLANAR}\npaths: {{family: arc, point_x: 0.5, point_y: 0.0, "
                                              "angle_deg: 90, length: 0.1, curvature: {random: [0, .inf]}}\n")
    (formats / "a_folder").mkdir()
    files["study_path_directory"] = formats / "path_directory.yaml"
    files["study_path_directory"].write_text(f"robot: {PLANAR}\npaths: {{family: file, files: [a_folder]}}\n")


def cases(folder: pathlib.Path, files: dict[str, pathlib.Path], trajectory: pathlib.Path,
          other_trajectory: pathlib.Path, short_trajectory: pathlib.Path) -> list[Case]:
    robot, html = str(PLANAR), str(folder / "out.html")
    out = []
    for name, fragment in [("mesh_absolute", "absolute paths are refused"), ("mesh_file_url", "URLs are refused"),
                           ("mesh_dotdot", "resolves outside"), ("mesh_http", "URLs are refused"),
                           ("mesh_package_escape", "resolves outside"), ("mesh_unknown_package", "not found"),
                           ("mesh_type", "files are accepted here"), ("mesh_symlink_out", "resolves outside"),
                           ("dae_absolute_texture", "outside the mesh's directory"),
                           ("dae_escaping_texture", "outside the mesh's directory"),
                           ("dae_garbage", "not a safe Collada file"), ("dae_xxe", "not a safe Collada file")]:
        out.append(Case(name, ["animate", str(files[name]), "--path", "thesis:2", "--trajectory", str(trajectory),
                               "--html", html], 1, fragment, (html,)))
    for name, fragment in [("urdf_texture", "absolute paths are refused"), ("mesh_scale_zero", "positive numbers"),
                           ("box_inf", "not a finite number"), ("gravity_huge", "beyond"),
                           ("force_huge", "beyond"), ("mass_word", "'five' is not a number"), ("mass_negative", "mass -5 kg"),
                           ("mass_huge", "1e308 is not a finite number of sensible size"), ("inertia_indefinite", "not positive semi-definite"),
                           ("inertia_triangle", "triangle inequality"), ("origin_nan", "not a finite number"),
                           ("version_2", '<pmsing version="2"> is not supported'), ("limits_reversed", "is above upper"),
                           ("chain_1000", "exceed the limit of 256 joints"),
                           ("chain_5000", "limit"), ("padded", "byte limit"),
                           ("xxe", "unsafe XML refused")]:
        out.append(Case(name, ["inspect", str(files[name]), "--json"], 1, fragment))
    out += [
        Case("erd_dotdot", ["inspect", "example-robot-data:../../../../etc/passwd"], 1, "a short name"),
        Case("erd_slash", ["inspect", "example-robot-data:ur_description/urdf/ur5_robot"], 1, "a short name"),
        # An open chain in joint coordinates evaluates q = x without kinematics: its joint limits still hold.
        Case("erd_beyond_limits", ["inspect", "example-robot-data:ur5", "--x=1e308,0,0,0,0,0"], 1, "outside its limits"),
    ]
    paths = folder / "paths"
    for name, fragment in [("alias_bomb", "anchors and aliases are not accepted"),
                           ("power_tower", "not finite"),
                           ("many_pieces", "pieces exceed the limit"),
                           ("cusp", "vanishes at s = 1.5707963"), ("huge_literal", "too large"),
                           ("knots_words", "knots must be a list of numbers"),
                           ("python_object", "only plain data"), ("deep", "nested"),
                           ("not_yaml", "not valid YAML")]:
        out.append(Case(f"path_{name}", ["verify", robot, "--path", str(paths / f"{name}.yaml"), "--json"], 1, fragment))
    out.append(Case("thesis_superscript", ["verify", robot, "--path", "thesis:²"], 1, "unknown path"))
    out.append(Case("thesis_7", ["verify", robot, "--path", "thesis:7"], 1, "does not exist"))
    trajectories = folder / "trajectories"
    for name, fragment in [("deep", "nested too deeply"), ("nan", "NaN is not a number"),
                           ("words", "must be a list of at most")]:
        out.append(Case(f"trajectory_{name}", ["check", robot, "--path", "thesis:2", "--trajectory",
                                               str(trajectories / f"{name}.json")], 1, fragment))
    for command in (["check"], ["simulate", "--controller", "modified"], ["animate", "--html", html]):
        out.append(Case(f"{command[0]}_other_path", [command[0], robot, "--path", "thesis:3", "--trajectory",
                                                     str(other_trajectory), *command[1:]], 1,
                        "planned for thesis:2, not thesis:3", (html,)))
        out.append(Case(f"{command[0]}_short_range", [command[0], robot, "--path", "thesis:2", "--trajectory",
                                                      str(short_trajectory), *command[1:]], 1,
                        "the trajectory spans s in [-2, 0.9", (html,)))
    glacial_html = str(folder / "glacial.html")
    out.append(Case("animate_glacial", ["animate", robot, "--path", "thesis:2", "--trajectory",
                                        str(trajectories / "glacial.json"), "--html", glacial_html], 0, ""))
    out.append(Case("simulate_fast_rate", ["simulate", robot, "--path", "thesis:2", "--trajectory",
                                           str(trajectories / "slow.json"), "--rate", "20000"], 1,
                    "at 20000 Hz simulations accept at most 30 s"))
    out.append(Case("simulate_glacial", ["simulate", robot, "--path", "thesis:2", "--trajectory",
                                         str(trajectories / "glacial.json"), "--controller", "modified"], 1,
                    "simulations accept at most 600 s"))
    plan_out = str(folder / "plan.json")
    for name, fragment in [("segments_empty", "non-empty list"), ("segments_bad", "must be numbers"),
                           ("segments_outside", "outside the path")]:
        out.append(Case(name, ["plan", robot, "--path", "thesis:2", "--method", "eta", "--segments",
                               str(trajectories / f"{name}.json"), "--out", plan_out], 1, fragment, (plan_out,)))
    options = [
        (["verify", robot, "--path", "thesis:2", "--sdot-max", "0"], "sdot-max 0 must be"),
        (["verify", robot, "--path", "thesis:2", "--sdot-max=-1"], "sdot-max -1 must be"),
        (["verify", robot, "--path", "thesis:2", "--sdot-max", "nan"], "must be a finite number"),
        (["verify", robot, "--path", "thesis:2", "--grid", "100000000"], "grid 100000000 must be"),
        (["verify", robot, "--path", "thesis:2", "--grid", "5"], "grid 5 must be"),
        (["verify", robot, "--path", "thesis:2", "--grid", "1e400"], "grid inf must be a finite number"),
        (["check", robot, "--path", "thesis:2", "--trajectory", str(trajectory), "--samples", "100000000"],
         "samples 100000000 must be"),
        (["simulate", robot, "--path", "thesis:2", "--trajectory", str(trajectory), "--controller", "modified",
          "--mass-scale", "inf"], "mass-scale inf must be a finite number"),
        (["simulate", robot, "--path", "thesis:2", "--trajectory", str(trajectory), "--controller", "modified",
          "--mass-scale", "0"], "mass-scale 0 must be"),
        (["simulate", robot, "--path", "thesis:2", "--trajectory", str(trajectory), "--controller", "modified",
          "--damping=-1,3"], "--damping REV -1 must be"),
        (["plan", robot, "--path", "thesis:2", "--method", "trapezoid", "--sdot-peak", "1e300", "--out", plan_out],
         "sdot-peak 1e+300 must be"),
        (["plan", robot, "--path", "thesis:2", "--method", "time-optimal", "--margin", "25", "--out", plan_out],
         "margin 25 must be a number in [0, 1), e.g. 0.25"),
        (["plan", robot, "--path", "thesis:2", "--method", "time-optimal", "--out", str(folder / "missing" / "t.json")],
         "does not exist"),
        (["plan", robot, "--path", "thesis:2", "--method", "time-optimal", "--out", str(folder)], "is a directory"),
        (["verify", robot, "--path", "thesis:2", "--plot", str(folder / "missing" / "p.png")], "does not exist"),
        (["verify", robot, "--path", "thesis:2", "--plot", str(PLANAR) + "/p.png"], "does not exist"),
        (["inspect", robot, "--x", "0.5,0.25,7"], "--x"),
        (["view", robot, "--seconds=-1"], "seconds -1 must be"),
        (["verify", robot, "--path", "thesis:2", "--plot", str(folder / "p.png"), "--ylim", "0"], "ylim 0 must be"),
        (["plan", robot, "--path", "thesis:2", "--method", "trapezoid", "--out", plan_out, "--export",
          str(folder / "e.csv"), "--rate", "nan"], "rate nan must be a finite number"),
        (["plan", robot, "--path", "thesis:2", "--method", "trapezoid", "--out", plan_out, "--export",
          str(folder / "e.csv"), "--rate", "1e9"], "rate 1000000000 must be"),
        (["plan", robot, "--path", "thesis:2", "--method", "trapezoid", "--out", plan_out, "--export",
          str(folder / "missing" / "e.csv")], "does not exist"),
        (["simulate", robot, "--path", "thesis:2", "--trajectory", str(trajectory), "--controller", "modified",
          "--out", str(folder / "run.txt")], "a table is written as .csv or .parquet"),
        (["simulate", robot, "--path", "thesis:2", "--trajectory", str(trajectory), "--controller", "modified",
          "--lost-deviation", "0"], "lost-deviation 0 must be"),
        (["simulate", robot, "--path", "thesis:2", "--trajectory", str(trajectory), "--rate", "nan"],
         "rate nan must be a finite number"),
        (["simulate", robot, "--path", "thesis:2", "--trajectory", str(trajectory), "--rate=-5"], "rate -5 must be"),
        (["simulate", robot, "--path", "thesis:2", "--trajectory", str(trajectory), "--rate", "1e9"],
         "rate 1000000000 must be"),
        (["simulate", robot, "--path", "thesis:2", "--trajectory", str(trajectory), "--uncertainty",
          str(ROOT / "robots" / "uncertainty" / "example16.yaml"), "--rate", "50"], "rate 50 must be"),
        (["plan", robot, "--path", "thesis:2", "--method", "time-optimal", "--uncertainty",
          str(ROOT / "robots" / "uncertainty" / "example16.yaml"), "--control-rate", "nan", "--out", plan_out],
         "control rate nan must be a finite number"),
        (["verify", robot, "--path", "thesis:2", "--uncertainty", str(ROOT / "robots" / "uncertainty" / "example16.yaml"),
          "--control-rate", "1e400"], "control rate inf must be"),
        (["verify", robot, "--path", "thesis:2", "--control-rate", "500"], "--control-rate needs --uncertainty"),
        (["verify", robot, "--path", "thesis:2", "--export", str(folder / "curves.json")],
         "a table is written as .csv or .parquet"),
    ]
    for k, (args, fragment) in enumerate(options):
        status = 2 if "must be" in fragment or "directory" in fragment or "does not exist" in fragment else 1
        out.append(Case(f"option_{k}", args, status, fragment, (plan_out,)))
    for name, fragment in [("mjcf_xxe", "not safe, well-formed XML"), ("mjcf_laughs", "not safe, well-formed XML"),
                           ("mjcf_bodies", "exceed the limit"), ("mjcf_mesh_absolute", "only relative paths"),
                           ("mjcf_mesh_escape", "outside the file's directory"), ("mjcf_include", "<include>"),
                           ("mjcf_gravity_huge", "beyond"), ("sdf_xxe", "not safe, well-formed XML"),
                           ("sdf_mass_nan", "finite"), ("spec_aliases", "anchors and aliases"),
                           ("spec_model_escape", "outside the spec's directory"),
                           ("gepetto_aliases", "anchors and aliases")]:
        out.append(Case(name, ["verify", str(files[name]), "--path", "thesis:2", "--json"]
                        + (["--task", "ee:x,y"] if not name.startswith("spec") else []), 1, fragment))
    results = str(folder / "results.parquet")
    for name, fragment in [("study_huge", "count must be a whole number"), ("study_aliases", "anchors and aliases"),
                           ("study_robot_secret", "malformed XML")]:
        out.append(Case(name, ["sweep", str(files[name]), "--out", results], 1, fragment, (results,)))
    for name, fragment in [("study_set_escape", "outside the study's folder"),
                           ("study_generator_code", "robot.generator must be one of"),
                           ("study_generator_range", "must be a number in"),
                           ("study_splines_huge", "count must be a whole number"),
                           ("study_path_escape", "is outside the study's folder"),
                           ("study_path_directory", "cannot read path file"),
                           ("study_simulate_members", "a count N in [1, 2000]"),
                           ("study_simulate_python_set", "only plain data"),
                           ("study_random_infinite", "finite numbers with low")]:
        out.append(Case(name, ["sweep", str(files[name]), "--out", results], 1, fragment, (results,)))
    for name, fragment in [("set_aliases", "anchors and aliases"), ("set_python", "only plain data"),
                           ("set_huge", "byte limit"), ("set_nan", "must be finite"),
                           ("set_negative_damping", "must lie in"), ("set_payload_huge", "must lie in")]:
        out.append(Case(name, ["verify", robot, "--path", "thesis:2", "--uncertainty", str(files[name])], 1, fragment))
    out.append(Case("demo_out_file", ["demo", "--out", str(PLANAR)], 1, "not a directory"))
    out.append(Case("demo_out_uncreatable", ["demo", "--out", str(PLANAR) + "/sub"], 1, "cannot be created"))
    out.append(Case("misspelled_flag", ["verify", robot, "--path", "thesis:2", "--gird", "10"], 2,
                    "unrecognized arguments: --gird", usage=True))
    return out


def run(args: list[str]) -> tuple[subprocess.CompletedProcess, float]:
    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))

    start = time.perf_counter()
    result = subprocess.run([sys.executable, "-m", "pmsing", *args], capture_output=True, text=True,
                            timeout=TIME_LIMIT, preexec_fn=limit, cwd=ROOT, env=os.environ | {"COLUMNS": "200"})
    return result, time.perf_counter() - start


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    folder = tmp_path_factory.mktemp("hostile")
    files = build_inputs(folder)
    trajectory = folder / "traj.json"
    plan, _ = run(["plan", str(PLANAR), "--path", "thesis:2", "--method", "trapezoid", "--out", str(trajectory)])
    assert plan.returncode == 0, plan.stderr
    doc = json.loads(trajectory.read_text())
    other = folder / "other.json"
    other.write_text(json.dumps(doc))
    short = folder / "short.json"
    keep = [i for i, s in enumerate(doc["s"]) if s <= 1.0]
    short.write_text(json.dumps({k: [doc[k][i] for i in keep] for k in ("s", "sdot", "sddot")} | {"path": "thesis:2"}))
    table = cases(folder, files, trajectory, other, short)
    results = run_forked([case.args for case in table])
    return folder, files, trajectory, {case.name: (case, *outcome) for case, outcome in zip(table, results)}


def run_forked(table: list[list[str]]) -> list[tuple[subprocess.CompletedProcess, float]]:
    """Every command line of ``table`` as :func:`run` runs it, each in its own process forked, two at a
    time, from one interpreter that did the imports once (tests/forked_cli.py; about 0.7 s saved per
    case); :func:`test_forked_runs_equal_the_real_command` holds the two ways to the same results."""
    request = {"cases": table, "cwd": str(ROOT), "memory": MEMORY_LIMIT, "time": TIME_LIMIT, "workers": 2,
               "env": {"COLUMNS": "200"}}
    runner = subprocess.run([sys.executable, str(ROOT / "tests" / "forked_cli.py")], input=json.dumps(request),
                            capture_output=True, text=True, timeout=TIME_LIMIT * len(table))
    assert runner.returncode == 0, runner.stderr[-3000:]
    out = []
    for args, (status, stdout, stderr, elapsed) in zip(table, json.loads(runner.stdout)):
        out.append((subprocess.CompletedProcess([sys.executable, "-m", "pmsing", *args], status, stdout, stderr),
                    elapsed))
    return out


class _AnyPath(dict):
    def __missing__(self, key: str) -> pathlib.Path:
        return pathlib.Path(key)


#: Case names, for parametrisation (the real table is built with real files in the fixture).
CASE_NAMES = [c.name for c in cases(pathlib.Path("x"), _AnyPath(), *(pathlib.Path("x"),) * 3)]


def test_table_is_large():
    assert len(CASE_NAMES) >= 60 and len(set(CASE_NAMES)) == len(CASE_NAMES)


@pytest.mark.parametrize("name", CASE_NAMES)
def test_hostile_case(outcomes, name):
    case, result, elapsed = outcomes[3][name]
    assert result.returncode == case.status, (case.name, result.returncode, result.stderr[-2000:])
    assert elapsed < TIME_LIMIT
    if case.status == 0:  # a hostile but valid input: bounded work, a result, no error line
        assert not result.stderr.strip(), (case.name, result.stderr[-2000:])
        return
    lines = [line for line in result.stderr.strip().splitlines() if line.strip()]
    if case.usage:  # the usage (argparse wraps it over several lines), then the one error line
        assert lines[0].startswith("usage: pmsing"), (case.name, result.stderr)
        first_error = next((k for k, line in enumerate(lines) if ": error:" in line), len(lines))
        lines = lines[first_error:]
    assert len(lines) == 1, (case.name, result.stderr[-2000:])
    assert "error" in lines[0] and case.fragment in lines[0], (case.name, lines[0])
    assert "Traceback" not in result.stderr and SECRET not in result.stdout + result.stderr, case.name
    for output in case.outputs:
        assert not os.path.exists(output), (case.name, output)
    assert elapsed < TIME_LIMIT


#: Cases run again by the real command (``python -m pmsing``) to hold the forked runner to it: one of
#: each command, the usage error, and a case that succeeds.
REAL_COMMAND_CASES = ("misspelled_flag", "animate_short_range", "mjcf_xxe", "set_aliases", "study_huge",
                      "segments_bad", "option_0", "demo_out_file", "simulate_glacial", "mesh_absolute")


def test_forked_runs_equal_the_real_command(outcomes):
    table = outcomes[3]
    for name in REAL_COMMAND_CASES:
        case, forked, _ = table[name]
        real, _ = run(case.args)
        assert (forked.returncode, forked.stdout, forked.stderr) == (real.returncode, real.stdout, real.stderr), name


def test_nothing_left_behind(outcomes):
    folder = outcomes[0]
    leftovers = [p for p in folder.rglob(".pmsing-*")]
    assert not leftovers


def test_confined_meshes_still_work(outcomes, tmp_path):
    """The positive controls: a mesh inside the robot's folder, and a Collada file whose texture is
    beside it, load and animate; the page holds no secret."""
    folder, files, trajectory, _ = outcomes
    for name in ("mesh_ok", "dae_ok"):
        html = tmp_path / f"{name}.html"
        result, _ = run(["animate", str(files[name]), "--path", "thesis:2", "--trajectory", str(trajectory),
                         "--html", str(html)])
        assert result.returncode == 0, result.stderr
        assert html.stat().st_size > 1000 and SECRET not in html.read_text(errors="replace")
