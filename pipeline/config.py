"""Building the library's frozen config dataclasses from (Hydra/OmegaConf) mappings.

Stages read the composed config and call :func:`build` at the edge; library code only ever sees
typed dataclasses. Unknown keys are errors, so a typo in ``conf/`` or an override fails loudly.
"""

from __future__ import annotations

import dataclasses
import functools
import typing
from pathlib import Path
from typing import Any, Mapping, Sequence, TypeVar

from omegaconf import DictConfig, OmegaConf

#: The repository's Hydra config directory.
CONF_DIR = Path(__file__).resolve().parents[1] / "conf"

T = TypeVar("T")


def _convert(tp: Any, value: Any) -> Any:
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if dataclasses.is_dataclass(tp) and isinstance(value, Mapping):
        return build(tp, value)
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], v) for v in value)
        if args:
            return tuple(_convert(a, v) for a, v in zip(args, value))
        return tuple(value)
    if origin is dict and isinstance(value, Mapping):
        return {k: _convert(args[1], v) for k, v in value.items()} if args else dict(value)
    if origin is typing.Union or str(origin) == "<class 'types.UnionType'>":
        options = [a for a in args if a is not type(None)]
        return None if value is None else _convert(options[0], value)
    return value


@functools.cache
def _type_hints(cls: type) -> dict[str, Any]:
    """``typing.get_type_hints`` of a dataclass, once per class (it evaluates every annotation
    string anew on each call: a third of a millisecond, paid per chunk by the retargeting)."""
    return typing.get_type_hints(cls)


def build(cls: type[T], mapping: Mapping[str, Any] | None) -> T:
    """An instance of dataclass ``cls`` from ``mapping`` (nested dataclasses and tuples
    converted; missing keys take the dataclass defaults)."""
    mapping = dict(mapping or {})
    hints = _type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(mapping) - names)
    if unknown:
        raise KeyError(f"unknown {cls.__name__} settings {unknown}; known: {sorted(names)}")
    return cls(**{k: _convert(hints[k], v) for k, v in mapping.items()})


def compose(overrides: Sequence[str] = (), conf_dir: Path = CONF_DIR) -> DictConfig:
    """The resolved Hydra composition of ``conf/`` with ``overrides``: what ``dvc exp run``
    writes to ``params.yaml`` and what every stage sees."""
    from hydra import compose as hydra_compose, initialize_config_dir

    with initialize_config_dir(str(conf_dir), version_base=None):
        cfg = hydra_compose(config_name="config", overrides=list(overrides))
    OmegaConf.resolve(cfg)
    return cfg
