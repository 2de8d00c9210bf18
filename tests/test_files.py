"""tlp_env.base.files, the one writer: links never followed, nothing half-written, one-line
errors."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

from tlp_env.base.files import (
    WriteError,
    atomic_path,
    atomic_write,
    open_stream,
    refuse_input_as_output,
    same_file,
)
from tlp_env.base.validation import ValidationError


def _outside(tmp_path):
    victim = tmp_path / "outside.txt"
    victim.write_text("precious")
    out = tmp_path / "out"
    out.mkdir()
    return victim, out


def test_atomic_write_replaces_a_planted_link_and_leaves_its_target(tmp_path):
    victim, out = _outside(tmp_path)
    (out / "report.md").symlink_to(victim)
    with atomic_write(out / "report.md", "w") as f:
        f.write("report")
    assert victim.read_text() == "precious"
    assert not (out / "report.md").is_symlink()
    assert (out / "report.md").read_text() == "report"
    assert sorted(p.name for p in out.iterdir()) == ["report.md"]


def test_atomic_write_leaves_nothing_on_an_exception(tmp_path):
    target = tmp_path / "x.bin"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError), atomic_write(target) as f:
        f.write(b"partial")
        raise RuntimeError("boom")
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.bin"]


def test_atomic_path_gives_the_umask_mode(tmp_path):
    old = os.umask(0o022)
    try:
        with atomic_path(tmp_path / "a.nc", suffix=".nc") as tmp:
            assert tmp.name.endswith(".nc") and tmp.parent == tmp_path
            tmp.write_bytes(b"data")
    finally:
        os.umask(old)
    assert (tmp_path / "a.nc").stat().st_mode & 0o777 == 0o644


def test_atomic_write_refuses_a_directory_at_the_name(tmp_path):
    (tmp_path / "report.md").mkdir()
    with pytest.raises(WriteError, match="is a directory"), \
            atomic_write(tmp_path / "report.md") as f:
        f.write(b"x")


def test_open_stream_refuses_a_link_and_an_existing_file(tmp_path):
    victim, out = _outside(tmp_path)
    (out / "r.mcap").symlink_to(victim)
    with pytest.raises(WriteError, match="already exists"):
        open_stream(out / "r.mcap")
    with open_stream(out / "r.mcap", force=True) as f:  # the link removed, never followed
        f.write(b"MCAP")
    assert victim.read_text() == "precious"
    assert (out / "r.mcap").read_bytes() == b"MCAP" and not (out / "r.mcap").is_symlink()


def test_of_two_streamed_writers_of_one_name_one_fails(tmp_path):
    first = open_stream(tmp_path / "same.mcap")
    with pytest.raises(WriteError):
        open_stream(tmp_path / "same.mcap")
    first.close()


def test_same_file_sees_through_links(tmp_path):
    a = tmp_path / "a"
    a.write_text("x")
    (tmp_path / "link").symlink_to(a)
    os.link(a, tmp_path / "hard")
    assert same_file(a, tmp_path / "link") and same_file(a, tmp_path / "hard")
    assert not same_file(a, tmp_path / "b")
    with pytest.raises(ValidationError, match=r"--save .* is the same file as the recording"):
        refuse_input_as_output(tmp_path / "link", {"the recording": a}, flag="--save")


def test_a_file_size_limit_ends_in_one_write_error_and_no_partial_file(tmp_path):
    code = textwrap.dedent(f"""
        import resource, signal, sys
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
        from tlp_env.base.files import atomic_write, WriteError
        try:
            with atomic_write({str(tmp_path / "big.bin")!r}) as f:
                f.write(b"x" * 100_000)
        except WriteError as exc:
            print(exc)
            sys.exit(3)
    """)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 3, res.stderr
    assert res.stdout.strip().endswith("the file is larger than the file-size limit allows")
    assert "big.bin" in res.stdout and res.stderr == ""
    assert list(tmp_path.iterdir()) == []
