"""URDF input a careless user or an attacker gives zerog from Python: paths of every kind Python
accepts, files that are not regular files or are too large, documents past the loader's limits
(on a thread with a small stack), implausible numbers, and errors that do not echo a file."""

import os
import threading
from pathlib import Path

import pytest

import zerog

INERTIAL = (
    '<inertial><origin xyz="0 0 0.1"/><mass value="1"/>'
    '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>'
)


def chain(links, revolute=lambda i: True, limit='lower="-1" upper="1" effort="1" velocity="1"'):
    parts = ['<robot name="chain">']
    parts += [f'<link name="l{i}">{INERTIAL}</link>' for i in range(links)]
    for i in range(1, links):
        kind = "revolute" if revolute(i) else "fixed"
        parts.append(
            f'<joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="0 0 0.01"/><axis xyz="0 1 0"/><limit {limit}/></joint>'
        )
    return "".join(parts) + "</robot>"


def on_small_stack(f, seconds=120):
    """Runs ``f`` on a thread with a 2 MiB stack and returns its result or exception; fails
    instead of hanging if it does not end."""
    result = {}

    def run():
        try:
            result["value"] = f()
        except BaseException as e:  # noqa: BLE001 - handed back to the test
            result["error"] = e

    old = threading.stack_size(2 << 20)
    try:
        t = threading.Thread(target=run, daemon=True)
        t.start()
    finally:
        threading.stack_size(old)
    t.join(seconds)
    assert not t.is_alive(), "the loader did not return"
    return result


@pytest.fixture
def urdf_file(tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(chain(3))
    return path


class FsPath:
    def __init__(self, path):
        self.path = path

    def __fspath__(self):
        return self.path


def test_every_kind_of_path_python_accepts(urdf_file):
    for path in (urdf_file, str(urdf_file), os.fsencode(urdf_file), FsPath(str(urdf_file)), FsPath(os.fsencode(urdf_file))):
        m = zerog.Model.from_urdf(path)
        assert m.joint_names == ["j1", "j2"], path
    with pytest.raises(TypeError):
        zerog.Model.from_urdf(3.5)


def test_a_path_with_undecodable_bytes_is_read_as_those_bytes(tmp_path):
    raw = os.fsencode(tmp_path) + b"/arm\xff.urdf"
    with open(raw, "w") as f:
        f.write(chain(2))
    assert zerog.Model.from_urdf(raw).dof == 1


def test_a_directory_is_refused_saying_so(tmp_path):
    with pytest.raises(zerog.UrdfError, match="is a directory: expected a regular file"):
        zerog.Model.from_urdf(tmp_path)


def test_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe.urdf"
    os.mkfifo(fifo)
    r = on_small_stack(lambda: zerog.Model.from_urdf(fifo), seconds=30)
    assert isinstance(r.get("error"), zerog.UrdfError), r
    assert "is a FIFO (named pipe): expected a regular file" in str(r["error"])


def test_dev_zero_is_refused_without_reading_it():
    with pytest.raises(zerog.UrdfError, match="is a character device"):
        zerog.Model.from_urdf("/dev/zero")


def test_a_file_over_the_size_limit_is_refused_unread(tmp_path):
    big = tmp_path / "big.urdf"
    with open(big, "wb") as f:
        f.truncate(3 << 30)  # sparse: nothing is written, and nothing must be read
    with pytest.raises(zerog.UrdfError, match=r"size is 3221225472 bytes, over the limit of 67108864 bytes"):
        zerog.Model.from_urdf(big)


def test_missing_file_is_still_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match="cannot read URDF file"):
        zerog.Model.from_urdf(tmp_path / "missing.urdf")


def test_deep_nesting_is_refused_on_a_small_stack():
    deep = '<robot name="d"><link name="a"/>' + "<gazebo>" * 100_000 + "</gazebo>" * 100_000 + "</robot>"
    r = on_small_stack(lambda: zerog.Model.from_urdf_string(deep))
    assert isinstance(r.get("error"), zerog.UrdfError), r
    assert "XML nesting depth is 65 levels, over the limit of 64" in str(r["error"])


def test_a_long_chain_loads_on_a_small_stack_and_a_longer_one_is_refused():
    # 4 096 links (the limit), mostly rigidly joined: two movable joints.
    r = on_small_stack(lambda: zerog.Model.from_urdf_string(chain(4096, lambda i: i % 1500 == 0)))
    assert "value" in r, r
    assert r["value"].joint_names == ["j1500", "j3000"]
    r = on_small_stack(lambda: zerog.Model.from_urdf_string(chain(5000)))
    assert isinstance(r.get("error"), zerog.UrdfError), r
    assert "number of <link> elements is 4097, over the limit of 4096" in str(r["error"])


def test_errors_do_not_echo_the_file(tmp_path):
    secret = tmp_path / "passwd"
    secret.write_text("root:x:0:0:root:/root:/bin/bash\n")
    with pytest.raises(zerog.UrdfError) as e:
        zerog.Model.from_urdf(secret)
    assert "root:x" not in str(e.value) and "text before the root element" in str(e.value)
    binary = tmp_path / "binary.urdf"
    binary.write_bytes(b"\x7fELF\x02\x01\x01\x00\xff\xfe")
    with pytest.raises(zerog.UrdfError, match=r"not UTF-8 text \(an invalid byte at offset 8\)"):
        zerog.Model.from_urdf(binary)


def test_a_second_robot_element_is_refused():
    one = chain(2)
    with pytest.raises(zerog.UrdfError, match="a second root element <robot>"):
        zerog.Model.from_urdf_string(one + one)


@pytest.mark.parametrize(
    "limit, message",
    [
        ('lower="-1" upper="1" effort="-5" velocity="1"', 'joint "j1" has <limit effort="-5">'),
        ('lower="-1" upper="1" effort="5" velocity="-1"', 'joint "j1" has <limit velocity="-1">'),
        ('lower="1" upper="-1" effort="5" velocity="1"', 'joint "j1" has <limit lower="1"> above upper="-1"'),
    ],
)
def test_contradictory_limits_are_refused_naming_the_joint(limit, message):
    with pytest.raises(zerog.UrdfError, match=message):
        zerog.Model.from_urdf_string(chain(2, limit=limit))


@pytest.mark.parametrize(
    "find, replace, message",
    [
        ('<mass value="1"/>', '<mass value="1e300"/>', 'link "l0" <mass value> is 1e300 kg'),
        ('ixx="0.1"', 'ixx="-1e300"', 'link "l0" <inertia ixx> is -1e300 kg m²'),
        ('<origin xyz="0 0 0.01"/>', '<origin xyz="1e300 0 0"/>', 'joint "j1" <origin xyz> is 1e300 m'),
    ],
)
def test_implausible_values_are_refused_naming_the_element(find, replace, message):
    with pytest.raises(zerog.UrdfError, match=message):
        zerog.Model.from_urdf_string(chain(2).replace(find, replace, 1))
