"""Every binding has a docstring beyond its signature, and the type stubs name every one."""

import ast
import inspect
import pathlib
import re

SIGNATURE = re.compile(r"^(\d+\. )?[\w.]*\(.*\) -> ")

import pytest


def public_bindings(module, prefix):
    for name, value in sorted(vars(module).items()):
        if name.startswith("_"):
            continue
        if inspect.ismodule(value):
            yield from public_bindings(value, f"{prefix}{name}.")
        elif isinstance(value, type):
            yield f"{prefix}{name}", value
            for member, attr in sorted(vars(value).items()):
                if member.startswith("_") or member in getattr(value, "__members__", {}) or member in ("name", "value"):
                    continue
                yield f"{prefix}{name}.{member}", attr
        else:
            yield f"{prefix}{name}", value


def doc_text(obj):
    doc = inspect.getdoc(obj.fget if isinstance(obj, property) and not obj.__doc__ else obj) or ""
    lines = [line for line in doc.splitlines() if line.strip()]
    # pybind11 starts with the signature(s); what is left is the binding's own text.
    return [line for line in lines if not SIGNATURE.match(line) and not line.startswith("Overloaded function")]


def test_every_binding_has_a_docstring(rm):
    missing = [name for name, obj in public_bindings(rm._rangemap, "") if callable(obj) or isinstance(obj, property)
               if not doc_text(obj)]
    assert missing == []


def test_stubs_parse_and_name_every_binding(rm):
    stub = pathlib.Path(rm.__file__).with_name("_rangemap.pyi")
    tree = ast.parse(stub.read_text(encoding="utf-8"))
    declared = set()

    def walk(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.ClassDef):
                # The submodule is declared as a namespace class of its own name.
                declared.add(prefix + child.name)
                walk(child, prefix + child.name + ".")
            elif isinstance(child, (ast.FunctionDef, ast.AnnAssign)):
                declared.add(prefix + (child.name if isinstance(child, ast.FunctionDef) else child.target.id))

    walk(tree, "")
    names = {name for name, _ in public_bindings(rm._rangemap, "")}
    assert names - declared == set()
    assert (pathlib.Path(rm.__file__).parent / "py.typed").exists()


def test_stub_signatures_match(rm):
    text = pathlib.Path(rm.__file__).with_name("_rangemap.pyi").read_text(encoding="utf-8")
    assert "def insertPointCloud(self: VoxelMap, points: object, sensor_origin: numpy.ndarray" in text
    assert "def at(self: io.Trajectory, t: float, max_gap: float = ...) -> Optional[Pose3D]" in text
    assert not [line for line in text.splitlines() if line.lstrip().startswith("def ") and "::" in line]
