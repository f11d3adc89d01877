"""Case files from Python: load one, build one from a dict, override keys, check it.

A Case is a case file plus a list of overrides: exactly what the CLI's ``crushlab <command>
<file> --set key=value ...`` reads. Every override is checked when it is set, by the command's
own checked reader (the same code and messages as the CLI), and recorded in the results and the
checkpoint as the CLI records ``--set``.
"""
import json
import math
import os
import tempfile

from . import _crushlab

CaseError = _crushlab.CaseError


def toml_value(value):
    """The TOML text of a Python value, as ``--set key=<text>`` would give it.

    bool -> true/false, int, float (repr; inf and nan), str -> a quoted string, list/tuple ->
    an array, dict -> an inline table. Anything else raises TypeError.
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # a TOML basic string
    if hasattr(value, "item") and callable(value.item) and getattr(value, "shape", None) == ():
        return toml_value(value.item())  # a NumPy scalar
    if isinstance(value, (list, tuple)) or (hasattr(value, "tolist") and getattr(value, "ndim", 0) == 1):
        items = value.tolist() if hasattr(value, "tolist") else value
        return "[" + ", ".join(toml_value(v) for v in items) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"cannot write {type(value).__name__} {value!r} as a TOML value "
                    "(numbers, booleans, strings, lists and dicts of them)")


def _toml_key(k):
    k = str(k)
    bare = k and all(c.isalnum() or c in "_-" for c in k)
    return k if bare else json.dumps(k)


def toml_text(d):
    """A TOML document of a dict: scalars and arrays first, then [tables] and [[arrays of tables]]."""
    out = []

    def is_table_array(v):
        return isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(x, dict) for x in v)

    def emit(table, prefix):
        for k, v in table.items():
            if not isinstance(v, dict) and not is_table_array(v):
                out.append(f"{_toml_key(k)} = {toml_value(v)}")
        for k, v in table.items():
            name = f"{prefix}.{_toml_key(k)}" if prefix else _toml_key(k)
            if isinstance(v, dict):
                out.append(f"\n[{name}]")
                emit(v, name)
            elif is_table_array(v):
                for item in v:
                    out.append(f"\n[[{name}]]")
                    emit(item, name)

    emit(d, "")
    return "\n".join(out).lstrip("\n") + "\n"


class Case:
    """A case file and its overrides (``--set``), checked by the command that reads it.

    >>> c = crushlab.Case.load("cases/crush/crush_2mm_reference.toml")
    >>> c.set("bond.tensile_strength", 2.0e8).set("series.tests", 4)
    >>> c.check()
    """

    def __init__(self, file, overrides=()):
        self.file = os.path.abspath(os.fspath(file))
        self.kind = _crushlab.case_kind(self.file)  # CaseError naming the file
        self._set = []
        for key, value in (overrides.items() if isinstance(overrides, dict) else overrides):
            self.set(key, value)

    @classmethod
    def load(cls, file, **overrides_by_key):
        """The case file `file`; keyword arguments are overrides with '__' for '.' (bond__tensile_strength=2e8)."""
        return cls(file, {k.replace("__", "."): v for k, v in overrides_by_key.items()})

    @classmethod
    def from_dict(cls, d, file=None):
        """A case from a dict of its tables ({"grain": {"path": ...}, "bond": {...}, ...}).

        It is written as TOML to `file` (default: a new file in a temporary folder), because
        results and checkpoints record the case file; relative paths in it (grain files) are
        relative to that file's folder, so give `file` beside them or use absolute paths.
        """
        if file is None:
            name = str(d.get("name", "case")) if isinstance(d, dict) else "case"
            folder = tempfile.mkdtemp(prefix="crushlab-case-")
            file = os.path.join(folder, "".join(c if c.isalnum() or c in "-_" else "_" for c in name) + ".toml")
        with open(file, "w", encoding="utf-8") as f:
            f.write(toml_text(d))
        return cls(file)

    # --- overrides ------------------------------------------------------------------------
    def set(self, key, value):
        """Overrides `key` (a dotted path, grain[1].count for an array of tables) with `value`.

        Checked at once by the command's reader: a wrong type, a value out of range or an
        unknown key raises CaseError with the CLI's message for ``--set key=<toml_value(value)>``.
        Setting a key again replaces its earlier override. Returns the case (calls chain).
        """
        try:
            text = toml_value(value)
        except TypeError as e:
            raise CaseError(f"--set {key}=...: {e}") from None
        key, text = _crushlab.parse_override(f"{key}={text}")  # the CLI's check of the key path
        candidate = [(k, v) for k, v in self._set if k != key] + [(key, text)]
        _crushlab.check(self.file, candidate)
        self._set = candidate
        return self

    def unset(self, key):
        """Drops the override of `key` (the file's value holds again)."""
        self._set = [(k, v) for k, v in self._set if k != key]
        return self

    @property
    def overrides(self):
        """The overrides as the CLI writes them: ["key=value", ...]."""
        return [f"{k}={v}" for k, v in self._set]

    def cli_args(self):
        """The case on a command line: [file, "--set", "key=value", ...]."""
        args = [self.file]
        for k, v in self._set:
            args += ["--set", f"{k}={v}"]
        return args

    def copy(self):
        c = Case.__new__(Case)
        c.file, c.kind, c._set = self.file, self.kind, list(self._set)
        return c

    def check(self, jobs=None):
        """`crushlab check`: the line it prints of a valid case (CaseError otherwise)."""
        if self.kind == "fem":
            import subprocess
            r = subprocess.run([_crushlab.cli_executable, "check"] + self.cli_args(), capture_output=True, text=True)
            if r.returncode != 0:
                raise CaseError(r.stderr.strip().removeprefix("error: "))
            return r.stdout.strip()
        return _crushlab.check(self.file, self._set, jobs or 0)

    def to_dict(self):
        """The case's tables as a dict, with the overrides applied (tomllib of the file)."""
        import tomllib
        with open(self.file, "rb") as f:
            d = tomllib.load(f)
        for k, v in self._set:
            value = tomllib.loads(f"v = {v}")["v"] if _parses(v) else v
            _assign(d, k, value)
        return d

    def keys(self):
        """Every key of this case kind (type, default, allowed, meaning) as Markdown (`crushlab keys`)."""
        return _crushlab.keys(self.kind)

    def __repr__(self):
        return f"Case({self.file!r}, kind={self.kind!r}, overrides={self.overrides!r})"


def _parses(v):
    import tomllib
    try:
        tomllib.loads(f"v = {v}")
        return True
    except tomllib.TOMLDecodeError:
        return False


def _assign(d, dotted, value):
    import re
    parts = dotted.split(".")
    for p in parts[:-1]:
        m = re.fullmatch(r"(.+)\[(\d+)\]", p)
        d = d.setdefault(m.group(1), [])[int(m.group(2))] if m else d.setdefault(p, {})
    d[parts[-1]] = value


def as_case(case):
    """A Case from a Case, a path, or a dict (from_dict)."""
    if isinstance(case, Case):
        return case
    if isinstance(case, dict):
        return Case.from_dict(case)
    return Case(case)
