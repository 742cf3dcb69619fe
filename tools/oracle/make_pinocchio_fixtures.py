#!/usr/bin/env python3
"""Regenerate zerog's Pinocchio reference fixtures.

Run from the repository root with a Python that has the packages of
tools/oracle/requirements.txt installed:

    python tools/oracle/make_pinocchio_fixtures.py

Everything under crates/dynamics/tests/fixtures/ is rewritten: one JSON file per
robot, the URDF copies under urdf/, the example-robot-data licence files and
README.md. The output is deterministic (a fixed numpy seed per robot).
Hand-written URDFs (source "fixture", e.g. urdf/synthetic7.urdf) are inputs, not
outputs: they live in the fixtures directory and are kept.

Conventions (zerog's model):
- fixed base; the chain runs from `base` (the URDF root link) to `tip`; every
  movable joint on the base->tip path is a coordinate, in path order; every
  movable joint off the path is locked at q = 0 (pin.buildReducedModel);
- continuous joints use one angle theta (Pinocchio: cos, sin);
- rnea = M(q) qdd + C(q, qd) qd + G(q), armature on the diagonal of M;
- regressor and dynamic parameters are Pinocchio's, raw (no armature column).
"""

import importlib.metadata
import json
import math
import shutil
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

REPO = Path(__file__).resolve().parents[2]
FIXTURES = REPO / "crates" / "dynamics" / "tests" / "fixtures"
GENERATOR = "tools/oracle/make_pinocchio_fixtures.py"
N_STATES = 100
QD_MAX = 2.0
QDD_MAX = 5.0
TOL = 1e-9
MOVABLE = ("revolute", "continuous", "prismatic")

# name, source ("erd" = example-robot-data robots dir, "repo" = repository root,
# "fixture" = hand-written URDF kept in the fixtures dir), path inside the source,
# tip link, seed, armature upper bound, tau scale.
ROBOTS = [
    dict(robot="kr210", source="repo", path="crates/dynamics/data/kr210l150.urdf",
         tip="tool0", seed=210, armature_max=20.0, tau_scale=5000.0),
    dict(robot="ur3", source="erd", path="ur_description/urdf/ur3_robot.urdf",
         tip="tool0", seed=3, armature_max=0.5, tau_scale=10.0),
    dict(robot="ur5", source="erd", path="ur_description/urdf/ur5_robot.urdf",
         tip="tool0", seed=5, armature_max=0.5, tau_scale=10.0),
    dict(robot="ur10", source="erd", path="ur_description/urdf/ur10_robot.urdf",
         tip="tool0", seed=10, armature_max=0.5, tau_scale=10.0),
    dict(robot="panda", source="erd", path="panda_description/urdf/panda.urdf",
         tip="panda_hand", seed=7, armature_max=0.5, tau_scale=10.0),
    dict(robot="kinova", source="erd", path="kinova_description/robots/kinova.urdf",
         tip="j2s6s200_end_effector", seed=6, armature_max=0.5, tau_scale=10.0),
    dict(robot="xarm7", source="erd", path="xarm_description/urdf/xarm7.urdf",
         tip="link_eef", seed=77, armature_max=0.5, tau_scale=10.0),
    dict(robot="z1", source="erd", path="z1_description/urdf/z1.urdf",
         tip="gripperStator", seed=1, armature_max=0.5, tau_scale=10.0),
    dict(robot="so100", source="erd", path="so_arm_description/urdf/so100.urdf",
         tip="gripper", seed=100, armature_max=0.5, tau_scale=10.0),
    # Synthetic test robot (see the comment at the top of its URDF): the tip must be
    # given, the off-path revolute aux_joint makes "the single moving leaf" ambiguous.
    dict(robot="synthetic7", source="fixture", path="urdf/synthetic7.urdf",
         tip="tool", seed=4207, armature_max=0.5, tau_scale=20.0),
]

# Upstream and licence of each example-robot-data description, as stated in the
# description's README.md inside the package.
UPSTREAM = {
    "ur_description": ("https://github.com/ros-industrial/universal_robot (kinetic-devel, ur_description)", "BSD"),
    "panda_description": ("https://github.com/frankaemika/franka_ros (noetic-devel, franka_description)", "Apache-2.0"),
    "kinova_description": ("https://github.com/Kinovarobotics/kinova-ros (melodic-devel, kinova_description)", "BSD"),
    "xarm_description": ("https://github.com/xArm-Developer/xarm_ros2", "BSD-3-Clause"),
    "z1_description": ("https://github.com/unitreerobotics/unitree_ros (robots/z1_description)", "MPL-2.0"),
    "so_arm_description": ("https://github.com/TheRobotStudio/SO-ARM100", "Apache-2.0"),
}


class Skip(Exception):
    """The robot cannot be a zerog serial chain; the message says why."""


def fail(msg):
    sys.exit(f"make_pinocchio_fixtures: ABORT: {msg}")


def erd_dist():
    return importlib.metadata.distribution("example-robot-data")


def erd_robots_dir():
    d = Path(erd_dist().locate_file("cmeel.prefix/share/example-robot-data/robots"))
    if not d.is_dir():
        fail(f"example-robot-data robots directory not found at {d}")
    return d


def erd_licence():
    for f in erd_dist().files or []:
        if f.name.upper().startswith("LICENSE") and "dist-info" in str(f):
            return Path(f.locate())
    fail("example-robot-data licence file not found in its dist-info")


# ---------------------------------------------------------------- URDF tree

def parse_urdf(path):
    root = ET.parse(path).getroot()
    links = [l.get("name") for l in root.findall("link")]
    joints = {}
    child_joint = {}
    for j in root.findall("joint"):  # direct children only (not <transmission>)
        info = dict(
            name=j.get("name"), type=j.get("type"),
            parent=j.find("parent").get("link"), child=j.find("child").get("link"),
            mimic=j.find("mimic") is not None,
        )
        joints[info["name"]] = info
        child_joint[info["child"]] = info
    roots = [l for l in links if l not in child_joint]
    if len(roots) != 1:
        fail(f"{path}: expected one root link, found {roots}")
    return dict(links=links, joints=joints, child_joint=child_joint, root=roots[0])


def chain_path(tree, base, tip):
    """Joints from base to tip, in path order."""
    if tip not in tree["links"]:
        fail(f"tip link {tip!r} not in URDF")
    path, link = [], tip
    while link != base:
        if link not in tree["child_joint"]:
            fail(f"base {base!r} is not an ancestor of tip {tip!r}")
        j = tree["child_joint"][link]
        path.append(j)
        link = j["parent"]
    return path[::-1]


# ---------------------------------------------------------------- helpers

def rel_close(a, b, tol=TOL):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.linalg.norm(a - b) <= tol * max(np.linalg.norm(b), 1e-12)


def check(cond, robot, what):
    if not cond:
        fail(f"{robot}: self-consistency check failed: {what}")


def sample_bounds(model, continuous):
    """Per-joint position sampling interval and velocity bound."""
    q_rng, qd_max = [], []
    for i in range(1, model.njoints):
        jm = model.joints[i]
        iq, iv = jm.idx_q, jm.idx_v
        vl = float(model.velocityLimit[iv])
        qd_max.append(min(QD_MAX, vl) if math.isfinite(vl) and vl > 0 else QD_MAX)
        if continuous[i - 1]:
            q_rng.append([-math.pi, math.pi])
            continue
        lo, hi = float(model.lowerPositionLimit[iq]), float(model.upperPositionLimit[iq])
        prismatic = "Prismatic" in jm.shortname() or jm.shortname().startswith("JointModelP")
        if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo or abs(lo) > 1e10 or abs(hi) > 1e10:
            if prismatic:
                fail(f"prismatic joint {model.names[i]} without usable limits")
            lo, hi = -math.pi, math.pi
        elif not prismatic and hi - lo >= 2 * math.pi:
            # huge limits (a full turn or more): sample one turn
            if lo <= -math.pi and hi >= math.pi:
                lo, hi = -math.pi, math.pi
            else:
                mid = 0.5 * (lo + hi)
                lo, hi = mid - math.pi, mid + math.pi
        q_rng.append([lo, hi])
    return q_rng, qd_max


def theta_to_pin(model, continuous, theta):
    q = np.zeros(model.nq)
    for i in range(1, model.njoints):
        jm = model.joints[i]
        t = theta[i - 1]
        if continuous[i - 1]:
            q[jm.idx_q] = math.cos(t)
            q[jm.idx_q + 1] = math.sin(t)
        else:
            q[jm.idx_q] = t
    return q


def sym(M):
    return np.triu(M) + np.triu(M, 1).T


def tolist(x):
    return np.asarray(x, dtype=float).tolist()


# ---------------------------------------------------------------- one robot

def build(spec, urdf_path):
    robot = spec["robot"]
    tree = parse_urdf(urdf_path)
    base, tip = tree["root"], spec["tip"]
    path = chain_path(tree, base, tip)
    for j in path:
        if j["type"] in ("floating", "planar"):
            raise Skip(f"{j['type']} joint {j['name']} on the base->tip path")
        if j["type"] in MOVABLE and j["mimic"]:
            raise Skip(f"mimic joint {j['name']} on the base->tip path")
        if j["type"] not in MOVABLE + ("fixed",):
            raise Skip(f"joint {j['name']} of unsupported type {j['type']}")
    chain = [j for j in path if j["type"] in MOVABLE]
    chain_names = [j["name"] for j in chain]
    locked = [n for n, j in tree["joints"].items() if j["type"] in MOVABLE and n not in chain_names]
    for n in locked:
        if tree["joints"][n]["type"] in ("floating", "planar"):
            raise Skip(f"{n} off the path is {tree['joints'][n]['type']}")

    full = pin.buildModelFromUrdf(str(urdf_path))  # mimic=False: every joint is free
    full_names = list(full.names)[1:]
    if sorted(full_names) != sorted(chain_names + locked):
        fail(f"{robot}: Pinocchio joints {full_names} != chain {chain_names} + locked {locked}")
    lock_ids = [full.getJointId(n) for n in locked]
    q0 = pin.neutral(full)
    for jid in lock_ids:
        jm = full.joints[jid]
        qn = q0[jm.idx_q:jm.idx_q + jm.nq]
        zero = np.array([1.0, 0.0]) if jm.nq == 2 else np.zeros(jm.nq)
        check(np.array_equal(qn, zero), robot, f"neutral of locked joint {full.names[jid]} is {qn}, not q = 0")
    # Pinocchio 4.1's buildReducedModel looks frames up by name and aborts when a
    # locked joint shares its name with a link (so100: joint and link "gripper").
    # Rename such joints inside the Pinocchio model only (the URDF is untouched).
    frame_names = [f.name for f in full.frames]
    for jid in lock_ids:
        name = full.names[jid]
        if frame_names.count(name) > 1:
            new = f"{name}#locked_joint"
            full.names[jid] = new
            for k, f in enumerate(full.frames):
                if f.name == name and f.type == pin.FrameType.JOINT and f.parentJoint == jid:
                    f.name = new
                    full.frames[k] = f
    model = pin.buildReducedModel(full, lock_ids, q0) if lock_ids else full

    names = list(model.names)[1:]
    check(names == chain_names, robot, f"reduced joints {names} != path order {chain_names}")
    check(list(model.parents)[1:] == list(range(model.njoints - 1)), robot, "reduced model is not a serial chain")
    continuous = []
    for i, j in enumerate(chain, start=1):
        jm = model.joints[i]
        is_cont = jm.nq == 2 and jm.nv == 1
        check(jm.nv == 1 and jm.nq in (1, 2), robot, f"joint {j['name']} has nq={jm.nq} nv={jm.nv}")
        check(is_cont == (j["type"] == "continuous"), robot, f"continuous flag mismatch on {j['name']}")
        continuous.append(is_cont)
    return model, base, tip, locked, chain_names, continuous


def generate(spec, urdf_path, urdf_rel, versions):
    robot = spec["robot"]
    model, base, tip, locked, joint_names, continuous = build(spec, urdf_path)
    n = model.nv
    rng = np.random.default_rng(spec["seed"])
    armature = rng.uniform(0.0, spec["armature_max"], n)
    model.armature = armature.copy()
    data = model.createData()
    # Same model without armature, to check Pinocchio adds it where expected.
    model0 = model.copy()
    model0.armature = np.zeros(n)
    data0 = model0.createData()
    gravity = tolist(model.gravity.linear)
    params = [tolist(model.inertias[i].toDynamicParameters()) for i in range(1, model.njoints)]
    p = np.concatenate(params)
    q_rng, qd_max = sample_bounds(model, continuous)
    lo, hi = np.array(q_rng).T
    qd_max = np.array(qd_max)

    states = []
    for _ in range(N_STATES):
        th = rng.uniform(lo, hi)
        qd = rng.uniform(-qd_max, qd_max)
        qdd = rng.uniform(-QDD_MAX, QDD_MAX, n)
        tau = rng.uniform(-1.0, 1.0, n) * spec["tau_scale"]
        q = theta_to_pin(model, continuous, th)

        rnea = pin.rnea(model, data, q, qd, qdd).copy()
        M_raw = pin.crba(model, data, q).copy()
        M = sym(M_raw)
        nle = pin.nonLinearEffects(model, data, q, qd).copy()
        C = pin.computeCoriolisMatrix(model, data, q, qd).copy()
        g = pin.computeGeneralizedGravity(model, data, q).copy()
        aba = pin.aba(model, data, q, qd, tau).copy()
        Y = pin.computeJointTorqueRegressor(model, data, q, qd, qdd).copy()

        # Armature: Pinocchio 4.1 includes it in rnea and crba (and aba).
        rnea0 = pin.rnea(model0, data0, q, qd, qdd)
        M0 = sym(pin.crba(model0, data0, q))
        check(rel_close(rnea, rnea0 + armature * qdd), robot, "rnea does not include armature*qdd")
        check(rel_close(M, M0 + np.diag(armature)), robot, "crba does not include the armature on the diagonal")
        check(rel_close(M, M.T, 0.0), robot, "M not symmetric")
        # aba consistent with crba (armature included)
        check(rel_close(aba, np.linalg.solve(M, tau - nle)), robot, "aba != solve(M, tau - nle)")
        # rnea = M qdd + C qd + G
        check(rel_close(rnea, M @ qdd + C @ qd + g), robot, "rnea != M qdd + C qd + G")
        check(rel_close(nle, C @ qd + g), robot, "nle != C qd + G")
        check(rel_close(g, pin.rnea(model, data, q, np.zeros(n), np.zeros(n))), robot, "G != rnea(q, 0, 0)")
        check(Y.shape == (n, 10 * n), robot, f"regressor shape {Y.shape}")
        check(rel_close(Y @ p + armature * qdd, rnea), robot, "regressor @ params + armature*qdd != rnea")

        states.append(dict(
            q=tolist(th), qd=tolist(qd), qdd=tolist(qdd), tau=tolist(tau),
            rnea=tolist(rnea), gravity_torque=tolist(g),
            mass_matrix=tolist(M), coriolis=tolist(C),
            aba=tolist(aba), regressor=tolist(Y),
        ))

    doc = {
        "generator": GENERATOR,
        "pinocchio_version": pin.__version__,
        "example_robot_data_version": versions["example-robot-data"],
        "numpy_version": np.__version__,
        "robot": robot,
        "urdf": urdf_rel,
        "base": base,
        "tip": tip,
        "locked_joints": locked,
        "joint_names": joint_names,
        "continuous": continuous,
        "gravity": gravity,
        "armature": tolist(armature),
        "parameters_pinocchio_order": params,
        # sampling metadata (informative)
        "seed": spec["seed"],
        "q_sample_range": q_rng,
        "qd_sample_max": tolist(qd_max),
        "qdd_sample_max": QDD_MAX,
        "tau_scale": spec["tau_scale"],
        "states": states,
    }
    return doc


def dump(doc):
    """JSON with one top-level key per line and one state per line."""
    parts = []
    for k, v in doc.items():
        if k == "states":
            body = ",\n".join("    " + json.dumps(s, allow_nan=False, separators=(",", ":")) for s in v)
            parts.append(f'  "states": [\n{body}\n  ]')
        else:
            parts.append(f"  {json.dumps(k)}: {json.dumps(v, allow_nan=False)}")
    text = "{\n" + ",\n".join(parts) + "\n}\n"
    json.loads(text)  # sanity
    return text


def write_readme(results, skipped, versions):
    L = []
    L.append("# Pinocchio reference fixtures")
    L.append("")
    L.append(f"Generated by `{GENERATOR}` with Pinocchio (`pin`) {pin.__version__}, "
             f"example-robot-data {versions['example-robot-data']}, numpy {np.__version__}. "
             "Do not edit by hand.")
    L.append("")
    L.append("Regenerate from the repository root (Python with `tools/oracle/requirements.txt` installed):")
    L.append("")
    L.append("```")
    L.append("pip install -r tools/oracle/requirements.txt")
    L.append("python tools/oracle/make_pinocchio_fixtures.py")
    L.append("```")
    L.append("")
    L.append("## Robots")
    L.append("")
    L.append("| robot | dof | URDF (relative to this dir) | origin | base | tip | locked joints | continuous |")
    L.append("|---|---|---|---|---|---|---|---|")
    for r in results:
        if r["source"] == "erd":
            origin = (f"example-robot-data {versions['example-robot-data']} (PyPI), "
                      f"`cmeel.prefix/share/example-robot-data/robots/{r['path']}`, copied byte for byte")
        elif r["source"] == "fixture":
            origin = "hand-written for this repository (synthetic test robot, no upstream; kept, not regenerated)"
        else:
            origin = f"this repository, `{r['path']}` (see `KR210_README.md` there)"
        cont = [n for n, c in zip(r["joint_names"], r["continuous"]) if c]
        L.append(f"| {r['robot']} | {len(r['joint_names'])} | `{r['urdf']}` | {origin} | `{r['base']}` | "
                 f"`{r['tip']}` | {', '.join(f'`{x}`' for x in r['locked_joints']) or '-'} | "
                 f"{', '.join(f'`{x}`' for x in cont) or '-'} |")
    L.append("")
    L.append("Upstream of the example-robot-data descriptions (from each description's README in the package):")
    L.append("")
    for d, (up, lic) in UPSTREAM.items():
        L.append(f"- `{d}`: {up}; licence {lic}.")
    L.append("")
    L.append("example-robot-data's own licence (BSD-2-Clause) is in `urdf/LICENSE_example-robot-data.txt`; "
             "`panda_description` ships its own Apache-2.0 licence, copied to `urdf/LICENSE_panda_description.txt`.")
    L.append("Mesh paths in the URDFs point nowhere here; zerog ignores geometry.")
    L.append("")
    if skipped:
        L.append("Left out:")
        L.append("")
        for name, why in skipped:
            L.append(f"- {name}: {why}")
        L.append("")
    L.append("## What the values mean")
    L.append("")
    L.append("- Fixed base at `base` (the URDF root link), chain to `tip`; coordinates are the movable joints on the "
             "path, in path order (`joint_names`). Movable joints off the path (`locked_joints`, e.g. fingers) are "
             "locked at q = 0 with `pin.buildReducedModel`; fixed joints are merged.")
    L.append("- `q` holds one angle per continuous joint; Pinocchio was called with (cos q, sin q).")
    L.append("- `armature` (random, per joint) is on the diagonal of `mass_matrix`, so "
             "`rnea = mass_matrix qdd + coriolis qd + gravity_torque` and `aba = mass_matrix^-1 (tau - coriolis qd - gravity_torque)`. "
             f"Pinocchio {pin.__version__} includes the armature in `rnea`, `crba` and `aba` itself; the generator "
             "checks this against a copy of the model with zero armature, and aborts otherwise.")
    L.append("- `mass_matrix` is `pin.crba` symmetrised from its upper triangle.")
    L.append("- `regressor` is `pin.computeJointTorqueRegressor` raw, shape (n, 10 n), without armature: "
             "`regressor @ concat(parameters_pinocchio_order) + armature * qdd = rnea`. "
             "`parameters_pinocchio_order` is `model.inertias[i].toDynamicParameters()` for joint bodies 1..n: "
             "`m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz`, inertia about the joint frame origin. "
             "Each joint body includes the links merged into it (fixed joints, locked subtrees). "
             "The root link's inertia (Pinocchio keeps it on the universe body) plays no part in fixed-base dynamics and is not stored.")
    L.append("- Damping and friction from URDF `<dynamics>` tags are not used (Pinocchio's rnea/aba ignore them).")
    L.append(f"- Checked in the generator to {TOL:g} relative (2-norm): rnea and crba contain the armature, "
             "aba = solve(M, tau - nle), rnea = M qdd + C qd + G, G = rnea(q, 0, 0), Y p + armature qdd = rnea.")
    L.append(f"- States: {N_STATES} per robot; q uniform in `q_sample_range` (the URDF limits; [-pi, pi] for "
             "continuous joints and for limits spanning a full turn or more), qd uniform in +-min(2, velocity limit), "
             f"qdd uniform in +-{QDD_MAX:g}, tau uniform in +-`tau_scale` (10 N m; 5000 N m for the KR210, 20 N m for synthetic7). "
             "Armature uniform in [0, 0.5] kg m^2 ([0, 20] for the KR210). Gravity [0, 0, -9.81].")
    L.append("- Besides the schema fields each JSON carries informative sampling metadata: `seed`, `q_sample_range`, "
             "`qd_sample_max`, `qdd_sample_max`, `tau_scale`.")
    L.append("")
    L.append("## Notes")
    L.append("")
    if not skipped:
        L.append("- Every requested robot loads as a serial chain; none was left out.")
    L.append("- panda: `panda_finger_joint2` mimics `panda_finger_joint1`; both are off the arm chain and locked at 0 "
             "(the URDF is parsed without mimic support, so both are ordinary joints before locking).")
    L.append("- so100: the joint `gripper` (moving the `jaw` link) has the same name as the link `gripper` (the tip). "
             "Pinocchio 4.1's `buildReducedModel` aborts on that name clash, so the generator renames the joint inside the "
             "Pinocchio model before locking it; the URDF copy is unchanged.")
    L.append("- synthetic7: hand-written URDF (`urdf/synthetic7.urdf`, described in its header comment) covering what the "
             "real arms do not: two prismatic joints (`j2` early, `j6` late), a continuous joint (`j4`), axes that are not "
             "axis-aligned (`j4`, `j6`, `j7`) and one along -z (`j3`), non-zero rpy in joint and inertial origins, full "
             "inertia tensors, a massive link on a fixed joint between `j3` and `j4`, a massive fixed side branch off "
             "`link3`, an off-path revolute `aux_joint` (massive child with a massive fixed grandchild) off `link5`, locked "
             "at 0, a massless flange and a massive tool on fixed joints after `j7`, and `<dynamics>` tags. The tip `tool` "
             "is given explicitly: because of `aux_joint` the tree has two moving leaves.")
    L.append("- Pinocchio 4.1's `crba` already returns the full symmetric matrix; symmetrising from the upper triangle changes nothing.")
    L.append("- Pinocchio keeps the root link's inertia (and links fixed to it) on the universe body; it is not a joint body.")
    L.append("")
    (FIXTURES / "README.md").write_text("\n".join(L))


def main():
    versions = {"example-robot-data": importlib.metadata.version("example-robot-data")}
    erd = erd_robots_dir()
    (FIXTURES / "urdf").mkdir(parents=True, exist_ok=True)
    # Start from a clean fixtures directory: remove what a previous run wrote
    # (but not the hand-written URDFs, which are inputs).
    keep = {(FIXTURES / s["path"]).resolve() for s in ROBOTS if s["source"] == "fixture"}
    for s in ROBOTS:
        if s["source"] == "fixture" and not (FIXTURES / s["path"]).is_file():
            fail(f"hand-written URDF {FIXTURES / s['path']} missing")
    for f in list(FIXTURES.glob("*.json")) + list((FIXTURES / "urdf").glob("*")):
        if f.resolve() not in keep:
            f.unlink()
    written = []

    def copy(src, dst):
        shutil.copyfile(src, dst)
        written.append(dst)

    copy(erd_licence(), FIXTURES / "urdf" / "LICENSE_example-robot-data.txt")
    copy(erd / "panda_description" / "LICENSE", FIXTURES / "urdf" / "LICENSE_panda_description.txt")

    results, skipped = [], []
    for spec in ROBOTS:
        robot = spec["robot"]
        if spec["source"] == "erd":
            src = erd / spec["path"]
            urdf_rel = f"urdf/{robot}.urdf"
            urdf_path = FIXTURES / urdf_rel
        elif spec["source"] == "fixture":
            urdf_rel = spec["path"]
            urdf_path = FIXTURES / urdf_rel
        else:
            urdf_path = REPO / spec["path"]
            urdf_rel = Path("../../" + str(Path(spec["path"]).relative_to("crates/dynamics"))).as_posix()
            assert (FIXTURES / urdf_rel).resolve() == urdf_path.resolve()
        try:
            if spec["source"] == "erd":
                shutil.copyfile(src, urdf_path)
            doc = generate(spec, urdf_path, urdf_rel, versions)
        except Skip as e:
            if spec["source"] == "erd" and urdf_path.exists():
                urdf_path.unlink()
            skipped.append((robot, str(e)))
            print(f"skipped {robot}: {e}")
            continue
        if spec["source"] == "erd":
            written.append(urdf_path)
        out = FIXTURES / f"{robot}.json"
        out.write_text(dump(doc))
        written.append(out)
        results.append(dict(spec, **{k: doc[k] for k in ("urdf", "base", "tip", "locked_joints", "joint_names", "continuous")}))
        cont = [n for n, c in zip(doc["joint_names"], doc["continuous"]) if c]
        print(f"{robot}: dof {len(doc['joint_names'])}, base {doc['base']}, tip {doc['tip']}, "
              f"locked {doc['locked_joints']}, continuous {cont}, {len(doc['states'])} states")

    write_readme(results, skipped, versions)
    written.append(FIXTURES / "README.md")
    print("wrote:")
    for f in written:
        print(f"  {f.relative_to(REPO)}  ({f.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
