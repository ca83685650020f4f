"""The one reader of YAML input files: configs, parameter files, sweep specs, campaign files.

:func:`read_yaml` reads a file of at most :data:`MAX_BYTES` (so that ``/dev/zero`` or a huge
file is refused, not read), decodes it as UTF-8 (a Latin-1, UTF-16 or binary file is refused
with the byte and line at fault), and parses it with :class:`Loader`, PyYAML's safe loader made
strict (on libyaml's C scanner and parser where PyYAML has it, as its wheels do: a 55-line
config in 1.4 ms instead of 7.2 ms; PyYAML's composer, constructor and resolver, in Python,
do the checks):

- a duplicate key in a mapping is an error naming the key and its line (PyYAML keeps the
  last one silently);
- anchors and aliases are refused (an alias "bomb" expands to gigabytes; no input needs them);
- collections nested more than :data:`MAX_DEPTH` levels deep are refused (PyYAML's composer
  recurses once per level: ``[[[[...]]]]`` 10,000 deep was a ``RecursionError``);
- YAML 1.1 floats without a decimal point (``1e-9``, ``2E+5``) and with an unsigned exponent
  (``1.0e9``) are numbers, as every YAML 1.2 reader and every user reads them (PyYAML's
  resolver makes them strings).

Every failure is an :class:`~rcsim.base.errors.InputError` (or the subclass the caller passes)
with one line naming the file, the line where known, and the reason.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from .errors import InputError
from .limits import MAX_DEPTH, TOO_DEEP, depth

MAX_BYTES = 10 * 1024 * 1024
"""Largest input file read (10 MiB; rcsim's inputs are a few kB)."""

_FLOAT_WITHOUT_DOT = re.compile(r"""^(?:[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+
                                    |[-+]?\.[0-9_]+[eE][-+]?[0-9]+)$""", re.X)


try:
    from yaml._yaml import CParser as _CParser
except ImportError:  # a PyYAML built without libyaml
    _CParser = None


class _Strict:
    """The checks, on PyYAML's composer (node by node) and constructor (mapping by mapping)."""

    def compose_node(self, parent: Any, index: Any) -> Any:
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None) is not None:
            raise yaml.composer.ComposerError(None, None, "YAML anchor or alias (anchors & and aliases * "
                                              "are not allowed)", event.start_mark)
        depth = getattr(self, "_rcsim_depth", 0)
        if depth >= MAX_DEPTH:
            raise yaml.composer.ComposerError(None, None, TOO_DEEP, event.start_mark)
        self._rcsim_depth = depth + 1
        try:
            return super().compose_node(parent, index)
        finally:
            self._rcsim_depth = depth

    def construct_mapping(self, node: Any, deep: bool = False) -> dict:
        if isinstance(node, yaml.MappingNode):
            self.flatten_mapping(node)
            seen: set[Any] = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    duplicate = key in seen
                    seen.add(key)
                except TypeError:  # an unhashable key: the base class reports it
                    continue
                if duplicate:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {key!r}", key_node.start_mark)
        return super().construct_mapping(node, deep=deep)


class PythonLoader(_Strict, yaml.SafeLoader):
    """PyYAML's safe loader without aliases, without duplicate keys, with YAML 1.2 floats, all
    in Python: :class:`Loader` where PyYAML was built without libyaml."""


if _CParser is not None:
    class Loader(_Strict, yaml.composer.Composer, _CParser, yaml.constructor.SafeConstructor,
                 yaml.resolver.Resolver):
        """:class:`PythonLoader` on libyaml's scanner and parser (:class:`yaml.CSafeLoader`'s):
        their events are composed by PyYAML's Python composer, which sees every anchor, alias
        and level (CSafeLoader's own composer is C), and constructed in Python."""

        def __init__(self, stream: str) -> None:
            _CParser.__init__(self, stream)
            yaml.composer.Composer.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
else:  # pragma: no cover - PyYAML's wheels include libyaml
    Loader = PythonLoader  # type: ignore[misc]

for _loader in {Loader, PythonLoader}:
    _loader.yaml_implicit_resolvers = {k: list(v) for k, v in
                                       yaml.resolver.Resolver.yaml_implicit_resolvers.items()}
    _loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_WITHOUT_DOT, list("-+0123456789."))


def _line_of(text: str, offset: int) -> int:
    return text.count("\n", 0, offset) + 1


def decode(raw: bytes, source: object, error: type[InputError] = InputError) -> str:
    """``raw`` as UTF-8 text (a leading byte-order mark dropped); anything else is ``error``."""
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise error(source, None, "not UTF-8 text (a UTF-16 byte-order mark); save the file as UTF-8")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise error(source, None, f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at line {line}); "
                    "save the file as UTF-8") from None
    nul = text.find("\0")
    if nul >= 0:
        raise error(source, None, f"not UTF-8 text (a NUL character at line {_line_of(text, nul)}: "
                    "UTF-16 or binary data); save the file as UTF-8")
    return text


def parse_yaml(text: str, source: object, error: type[InputError] = InputError,
               loader: type = Loader) -> Any:
    """Parse YAML ``text`` with ``loader`` (:class:`Loader`, or :class:`PythonLoader`); a syntax
    error, a duplicate key or an alias is ``error(source, None, "... at line N: ...")``."""
    try:
        return yaml.load(text, Loader=loader)  # noqa: S506 - both loaders are safe loaders
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = ", ".join(filter(None, (exc.context, exc.problem))) or str(exc).splitlines()[0]
        if problem.endswith("found character that cannot start any token") and mark is not None:  # which?
            line = text.splitlines()[mark.line] if mark.line < len(text.splitlines()) else ""
            problem += f" ({line[mark.column]!r})" if mark.column < len(line) else ""
        if problem.endswith("exceeded maximum nesting depth"):  # libyaml's own limit, 1,000 levels: met
            problem = TOO_DEEP  # while it scans ahead of the composer's 50
        if problem.startswith(("duplicate key", "YAML anchor", "nested more than")):  # ours: valid YAML
            head, _, tail = problem.partition(" (")
            raise error(source, None, f"{head}{where}" + (f" ({tail}" if tail else "")) from None
        raise error(source, None, f"malformed YAML{where}: {problem}") from None
    except yaml.YAMLError as exc:
        raise error(source, None, f"malformed YAML: {str(exc).splitlines()[0]}") from None


def read_text(path: str | Path, error: type[InputError] = InputError, limit: int = MAX_BYTES) -> str:
    """The UTF-8 text of the file ``path``, at most ``limit`` bytes; every failure is ``error``."""
    p = Path(path)
    try:
        with open(p, "rb") as f:
            raw = f.read(limit + 1)
    except FileNotFoundError:
        raise error(p, None, "file not found") from None
    except IsADirectoryError:
        raise error(p, None, "is a directory, not a file") from None
    except OSError as exc:
        raise error(p, None, f"cannot read: {exc.strerror or exc}") from None
    if len(raw) > limit:
        raise error(p, None, f"larger than {limit // (1024 * 1024)} MB; not read")
    return decode(raw, p, error)


def read_yaml(path: str | Path, error: type[InputError] = InputError, what: str | None = None) -> Any:
    """Read and parse the YAML file ``path``. With ``what`` (``"a config"``), the document must
    be a mapping (``"a config must be a YAML mapping"`` otherwise)."""
    data = parse_yaml(read_text(path, error), Path(path), error)
    if what is not None and not isinstance(data, dict):
        raise error(Path(path), None, f"{what} must be a YAML mapping")
    return data


__all__ = ["MAX_BYTES", "MAX_DEPTH", "TOO_DEEP", "Loader", "PythonLoader", "decode", "depth", "parse_yaml",
           "read_text", "read_yaml"]
