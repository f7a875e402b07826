"""auvtrack.safe_io: checked output directories, atomic writes, strict JSON."""

import errno
import json
import math
import os
import stat
import threading
from pathlib import Path

import numpy as np
import pytest
from auvtrack import safe_io


def test_empty_path_is_refused():
    with pytest.raises(ValueError, match="--out: an empty path"):
        safe_io.prepare_output_dir("")
    with pytest.raises(ValueError, match="out_dir: an empty path"):
        safe_io.prepare_output_dir("  ", what="out_dir")


def test_a_file_is_not_an_output_directory(tmp_path):
    f = tmp_path / "x"
    f.write_text("keep")
    with pytest.raises(ValueError, match="not a directory"):
        safe_io.prepare_output_dir(f, force=True)
    assert f.read_text() == "keep"


def test_non_empty_directory_needs_force(tmp_path):
    (tmp_path / "old.txt").write_text("keep")
    with pytest.raises(ValueError, match="not empty"):
        safe_io.prepare_output_dir(tmp_path)
    assert safe_io.prepare_output_dir(tmp_path, force=True) == tmp_path
    assert (tmp_path / "old.txt").read_text() == "keep"
    assert sorted(os.listdir(tmp_path)) == ["old.txt"]  # the probe file is gone


def test_new_directory_is_created_with_parents(tmp_path):
    out = safe_io.prepare_output_dir(tmp_path / "a" / "b")
    assert out.is_dir() and not any(out.iterdir())


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only directories")
def test_unwritable_directory_is_refused(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(ValueError, match="cannot write"):
            safe_io.prepare_output_dir(ro)
    finally:
        ro.chmod(0o700)


def test_check_output_file(tmp_path):
    assert safe_io.check_output_file(tmp_path / "r.json") == tmp_path / "r.json"
    assert not (tmp_path / "r.json").exists()
    with pytest.raises(ValueError, match="is a directory"):
        safe_io.check_output_file(tmp_path)
    with pytest.raises(ValueError, match="does not exist"):
        safe_io.check_output_file(tmp_path / "missing" / "r.json")
    with pytest.raises(ValueError, match="empty path"):
        safe_io.check_output_file("")


def test_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "result.npz"
    safe_io.savez(target, a=np.arange(3.0))
    before = target.read_bytes()

    class Boom(Exception):
        pass

    with pytest.raises(Boom), safe_io.atomic_writer(target, "wb") as f:
        f.write(b"truncated")
        raise Boom
    assert target.read_bytes() == before
    assert os.listdir(tmp_path) == ["result.npz"]
    np.testing.assert_array_equal(np.load(target)["a"], np.arange(3.0))


def test_failed_figure_write_leaves_the_old_file(tmp_path):
    target = tmp_path / "f.png"
    target.write_bytes(b"old")

    class Figure:
        def savefig(self, f, **kwargs):
            f.write(b"partial")
            raise OSError(28, "No space left on device")

    with pytest.raises(OSError, match="No space"):
        safe_io.savefig(Figure(), target)
    assert target.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["f.png"]


def test_written_file_has_ordinary_permissions(tmp_path):
    umask = os.umask(0o022)
    try:
        path = safe_io.write_text(tmp_path / "a.txt", "x")
    finally:
        os.umask(umask)
    assert os.stat(path).st_mode & 0o777 == 0o644


def test_strict_json_has_no_nan_or_infinity(tmp_path):
    data = {
        "a": math.nan,
        "b": [np.float64(np.inf), -math.inf, 1.5],
        "c": np.array([1.0, np.nan]),
        "d": np.int64(3),
        "e": np.bool_(True),
        4: "key made str",
    }
    text = safe_io.json_text(data)
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text) == {
        "a": None,
        "b": [None, None, 1.5],
        "c": [1.0, None],
        "d": 3,
        "e": True,
        "4": "key made str",
    }
    path = safe_io.write_json(tmp_path / "m.json", data)
    with open(path) as f:
        assert json.load(f)["a"] is None


def test_atomic_writer_rejects_other_modes(tmp_path):
    with pytest.raises(ValueError, match="mode"), safe_io.atomic_writer(tmp_path / "x", "a"):
        pass


def _is_char_device(path):
    return os.path.exists(path) and stat.S_ISCHR(os.stat(path).st_mode)


def test_a_named_pipe_receives_the_content_and_stays_a_pipe(tmp_path):
    # Renaming a temporary file over the target would replace the pipe with a regular file and
    # the reader would see nothing.
    fifo = tmp_path / "out.fifo"
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_bytes()), daemon=True)
    reader.start()
    safe_io.write_text(fifo, "through the pipe\n")
    reader.join(timeout=10)
    assert received == [b"through the pipe\n"]
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert os.listdir(tmp_path) == ["out.fifo"]  # no temporary left beside it
    assert safe_io.check_output_file(fifo) == fifo


@pytest.mark.skipif(not _is_char_device("/dev/null"), reason="/dev/null is not a device here")
def test_dev_null_receives_every_format_and_stays_a_device():
    # savez's zip format seeks while writing, which /dev/null answers with position 0.
    assert safe_io.check_output_file("/dev/null") == Path("/dev/null")
    safe_io.write_json("/dev/null", {"a": 1.0})
    safe_io.savez("/dev/null", a=np.arange(3.0))
    with safe_io.atomic_path("/dev/null") as name:  # for writers that open the file themselves
        Path(name).write_bytes(b"x")
    assert not os.path.exists(name)  # the temporary copied from is removed
    assert _is_char_device("/dev/null")


@pytest.mark.skipif(not _is_char_device("/dev/full"), reason="/dev/full is not a device here")
def test_dev_full_reports_the_full_device_and_stays_a_device():
    with pytest.raises(OSError) as e:
        safe_io.write_text("/dev/full", "x" * 100_000)
    assert e.value.errno == errno.ENOSPC
    assert _is_char_device("/dev/full")
    with pytest.raises(OSError, match="No space"):
        safe_io.savez("/dev/full", a=np.arange(3.0))
    assert _is_char_device("/dev/full")


def test_a_symbolic_link_is_followed_and_stays_a_link(tmp_path):
    (tmp_path / "real").mkdir()
    real = tmp_path / "real" / "r.json"
    real.write_text("old")
    link = tmp_path / "r.json"
    link.symlink_to(real)
    safe_io.write_json(link, {"a": 2})
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert json.loads(real.read_text()) == {"a": 2}
    assert os.listdir(tmp_path / "real") == ["r.json"]
    # A dangling link: the file it names is created, as open() would.
    real.unlink()
    safe_io.write_text(link, "new")
    assert link.is_symlink() and real.read_text() == "new"
