"""The command line, ``python -m sweep`` (``beam-sweep``): its commands and their options
(docs/cli.md).

- ``commands``: the parser and :func:`main`;
- ``options``: what the commands share (spellings, name=value lists, exit statuses);
- ``maps``: ``run`` (a sweep and its figures) and ``plot``;
- ``simulate``: ``simulate``, one run into a file and its figure;
- ``orbit``: ``orbit``, one periodic orbit or its branch;
- ``scenarios``: the runner behind ``scripts/figure*.py``."""

from sweep.faces import lazy

# name → the module of this wing that defines it, loaded when the name is first used
_FACE = {
    "main": "commands",
}
_MODULES = ()

__all__ = sorted([*_FACE, *_MODULES])
__getattr__, __dir__ = lazy(__name__, _FACE, _MODULES)
