"""The sandboxed child loads kinlib and its own package from bytecode the grader compiled.

The sandbox is read-only and its Python writes no bytecode, so a module only
the child imports (the child harness, the zygote) would otherwise be compiled
from source in every child of every submission.
"""
import compileall
import importlib.util
import py_compile
from pathlib import Path

from autograder.grader.sandbox import bubblewrap


def test_the_grader_compiles_the_child_modules_the_sandbox_cannot_compile_itself():
    sources = [bubblewrap.CHILD_PACKAGE / "child.py", bubblewrap.CHILD_PACKAGE / "zygote.py",
               bubblewrap.KINLIB / "bone.py"]
    compiled = [importlib.util.cache_from_source(str(source)) for source in sources]
    for path in compiled:
        Path(path).unlink(missing_ok=True)
    bubblewrap.compile_child_code.__wrapped__()
    for source, path in zip(sources, compiled):
        data = Path(path).read_bytes()
        assert data[:4] == importlib.util.MAGIC_NUMBER, source
        # the stamp is the source's: the child's Python accepts it instead of compiling again
        py_compile.compile(str(source), cfile=str(path) + ".check", doraise=True)
        assert data[8:16] == Path(str(path) + ".check").read_bytes()[8:16]
        Path(str(path) + ".check").unlink()


def test_a_grader_that_cannot_write_there_goes_on(monkeypatch):
    def refused(*args, **kwargs):
        raise PermissionError("read-only install")

    monkeypatch.setattr(compileall, "compile_dir", refused)
    bubblewrap.compile_child_code.__wrapped__()   # nothing written, nothing raised
