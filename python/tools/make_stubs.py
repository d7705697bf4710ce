#!/usr/bin/env python3
"""Writes the type stubs (.pyi) of rangemap._rangemap from the compiled module's own signatures.

pybind11 puts each binding's signature on the first line of its docstring; this turns those
into stub declarations, so the stubs always match the module they were made from. A C++ type
name left in a signature (a type used before it was registered) is an error, not a stub with
`std::...` in it.

    make_stubs.py --package-dir <build>/python --out <build>/python/rangemap/_rangemap.pyi
"""

import argparse
import importlib
import inspect
import re
import sys

SPECIAL = {"__init__", "__len__", "__getitem__", "__iter__", "__next__", "__repr__", "__add__", "__sub__", "__eq__",
           "__enter__", "__exit__"}


def split_top_level(text):
    """Splits at commas outside brackets and quotes."""
    parts, depth, quote, current = [], 0, None, ""
    for ch in text:
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "([{<":
            depth += 1
        elif ch in ")]}>":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(current.strip())
            current = ""
            continue
        current += ch
    if current.strip():
        parts.append(current.strip())
    return parts


def strip_subscript(text, prefix):
    """numpy.ndarray[numpy.float64[3, 1]] → numpy.ndarray."""
    out, i = "", 0
    while True:
        j = text.find(prefix + "[", i)
        if j < 0:
            return out + text[i:]
        out += text[i:j] + prefix
        k, depth = j + len(prefix), 0
        while k < len(text):
            depth += {"[": 1, "]": -1}.get(text[k], 0)
            k += 1
            if depth == 0:
                break
        i = k


def clean_type(text, where):
    text = strip_subscript(text.strip(), "numpy.ndarray")
    text = text.replace("rangemap._rangemap.io.", "io.").replace("rangemap._rangemap.", "")
    text = re.sub(r"\b(float|int|bool)\[\d+\]", r"\1", text)
    if "::" in text or "<" in text:
        raise SystemExit(f"make_stubs: a C++ type in the signature of {where}: {text} (register it before its first use)")
    return text


def parse_signature(line, where):
    """'name(a: int, b: float = 1.0) -> str' → ('(a: int, b: float = ...)', 'str')."""
    m = re.match(r"^\s*(?:\d+\.\s*)?[\w.]*\((.*)\)\s*->\s*(.+)$", line)
    if not m:
        raise SystemExit(f"make_stubs: no signature in the docstring of {where}: {line!r}")
    params = []
    for p in split_top_level(m.group(1)):
        name, _, rest = p.partition(":")
        type_, eq, _default = rest.partition("=")
        params.append(f"{name.strip()}: {clean_type(type_, where)}" + (" = ..." if eq else "") if rest else name.strip())
    return "(" + ", ".join(params) + ")", clean_type(m.group(2), where)


def signatures_and_doc(obj, where):
    """Every (params, return) of a binding and the text of its docstring after the signatures."""
    doc = inspect.getdoc(obj) or ""
    lines = doc.splitlines()
    if len(lines) > 1 and lines[1].startswith("Overloaded function."):
        lines = lines[1:]  # pybind11 puts a generic (*args, **kwargs) line first
    if lines and lines[0].startswith("Overloaded function."):
        sigs, texts = [], []
        for block in re.split(r"\n\d+\. ", "\n" + "\n".join(lines[2:]))[1:]:
            first, _, rest = block.partition("\n")
            sigs.append(parse_signature(first, where))
            texts.append(rest.strip())
        return sigs, "\n".join(t for t in texts if t)
    return [parse_signature(lines[0], where)] if lines else [], "\n".join(lines[1:]).strip()


def docstring(text, indent):
    if not text:
        return ""
    body = text.replace("\\", "\\\\").replace('"""', '\\"\\"\\"')
    return f'{indent}    """{body}"""\n'


def emit_function(name, obj, indent, where, decorator=None):
    sigs, text = signatures_and_doc(obj, where)
    if not sigs:
        raise SystemExit(f"make_stubs: {where} has no docstring signature")
    out = ""
    for params, ret in sigs:
        if len(sigs) > 1:
            out += f"{indent}@overload\n"
        if decorator:
            out += f"{indent}@{decorator}\n"
        out += f"{indent}def {name}{params} -> {ret}:\n{docstring(text, indent) or indent + '    ...' + chr(10)}"
        if docstring(text, indent):
            out += f"{indent}    ...\n"
    return out


def emit_property(name, prop, indent, where):
    _, ret = signatures_and_doc(prop.fget, where)[0][0]
    text = inspect.getdoc(prop) or ""
    out = f"{indent}@property\n{indent}def {name}(self) -> {ret}:\n{docstring(text, indent)}{indent}    ...\n"
    if prop.fset is not None:
        out += f"{indent}@{name}.setter\n{indent}def {name}(self, value: {ret}) -> None: ...\n"
    return out


def emit_class(cls, indent, qualname):
    bases = ", ".join(clean_type(b.__module__ + "." + b.__qualname__, qualname) for b in cls.__bases__
                      if b.__module__.startswith("rangemap"))
    out = f"{indent}class {cls.__name__}{'(' + bases + ')' if bases else ''}:\n{docstring(inspect.getdoc(cls) or '', indent)}"
    members = getattr(cls, "__members__", None)
    if members:
        out += "".join(f"{indent}    {m}: ClassVar[{cls.__name__}]\n" for m in members)
        out += f"{indent}    def __int__(self) -> int: ...\n{indent}    @property\n{indent}    def name(self) -> str: ...\n"
    for name, attr in sorted(cls.__dict__.items()):
        where = f"{qualname}.{name}"
        if name.startswith("_") and name not in SPECIAL:
            continue
        if members and name in members:
            continue
        if name == "__init__" and not (inspect.getdoc(attr) or "").lstrip("0123456789. ").startswith(("__init__(", "Overloaded")):
            continue  # no constructor bound: instances come from the library only
        if isinstance(attr, type):
            out += emit_class(attr, indent + "    ", where)
        elif isinstance(attr, staticmethod):
            out += emit_function(name, attr.__func__, indent + "    ", where, "staticmethod")
        elif isinstance(attr, property):
            if members and name in ("name", "value"):
                continue
            out += emit_property(name, attr, indent + "    ", where)
        elif callable(attr) and not members or (members and callable(attr) and name == "__init__"):
            out += emit_function(name, attr, indent + "    ", where)
    return out + "\n"


def emit_module(module, indent, qualname):
    out = ""
    for name, attr in sorted(vars(module).items()):
        if name.startswith("_"):
            continue
        if isinstance(attr, type):
            if issubclass(attr, BaseException):
                out += f"{indent}class {name}(OSError):\n{docstring(inspect.getdoc(attr) or '', indent)}{indent}    path: str\n" \
                       f"{indent}    offset: Optional[int]\n{indent}    line: Optional[int]\n\n"
            else:
                out += emit_class(attr, indent, f"{qualname}.{name}")
        elif inspect.isfunction(attr):  # a pure-Python helper the package adds (io.read)
            params = str(inspect.signature(attr))
            deco = f"{indent}@staticmethod\n" if indent else ""
            out += f"{deco}{indent}def {name}{params} -> Any:\n{docstring(inspect.getdoc(attr) or '', indent)}{indent}    ...\n"
        elif inspect.isbuiltin(attr) or callable(attr):
            out += emit_function(name, attr, indent, f"{qualname}.{name}", "staticmethod" if indent else None)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--package-dir", required=True, help="the folder holding the rangemap package")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    sys.path.insert(0, args.package_dir)
    module = importlib.import_module("rangemap._rangemap")
    text = ('"""Type stubs of rangemap._rangemap, made by python/tools/make_stubs.py from the module itself."""\n'
            "from typing import Any, Callable, ClassVar, Dict, Iterable, Iterator, List, Optional, Tuple, Union, overload\n\n"
            "import numpy\n\n")
    text += emit_module(module, "", "rangemap")
    text += f"class io:\n{docstring(inspect.getdoc(module.io) or '', '')}"
    text += emit_module(module.io, "    ", "rangemap.io")
    with open(args.out, "w", encoding="utf-8") as f:
        f.write(text)


if __name__ == "__main__":
    main()
