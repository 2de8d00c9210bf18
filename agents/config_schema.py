"""The declared schema of a training configuration (pydantic), and its errors as one line.

Each checked value is a field whose type, range or choices are declared once, with the
allowed values in words (``rule``); pydantic's first error becomes one line in the
project's wording (:mod:`tlp_env.base.validation`) that names the key as the caller
wrote it: ``TrainConfig.algo_kwargs.gamma must be in [0, 1], got 1.5`` for a config,
``--algo-kwarg gamma must be in [0, 1], got 1.5`` for a flag.

* :func:`real`, :func:`integer`, :data:`BOOL`, :func:`choice`: the field types;
* :func:`kwargs_model`: a model of keyword arguments (``algo_kwargs`` of one algorithm,
  ``policy_kwargs``) that refuses unknown keys;
* :func:`one_line`: the message of a ``pydantic.ValidationError``.

This module imports only pydantic and :mod:`tlp_env.base.validation`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, StrictBool, StrictInt
from pydantic import ValidationError as PydanticError

from tlp_env.base.validation import ValidationError, describe_range, is_integer, is_real

__all__ = ["BOOL", "FROZEN", "RULE", "choice", "integer", "kwargs_model", "one_line", "real",
           "rule_of"]

#: The key of a field's allowed values in words (in its ``json_schema_extra``).
RULE = "rule"
#: Models of this module's kind: unknown keys are errors; parsed values cannot change.
FROZEN = ConfigDict(extra="forbid", frozen=True, arbitrary_types_allowed=False)


def _rule(words: str, kind: str = "") -> dict[str, str]:
    return {RULE: words, "kind": kind}


def real(*, gt: float | None = None, ge: float | None = None, le: float | None = None,
         unit: str = "", none: bool = False, words: str | None = None) -> Any:
    """A finite real number (an integer is accepted, a bool is not) in a range [unit]."""
    text = words or describe_range(gt=gt, ge=ge, le=le, unit=unit)
    number = Annotated[float, Field(strict=True, allow_inf_nan=False, gt=gt, ge=ge, le=le)]
    rule = Field(json_schema_extra=_rule(text + (" or None" if none else ""), "real"))
    return Annotated[number | None if none else number, rule]  # type: ignore[return-value]


def integer(lo: int | None = None, hi: int | None = None) -> Any:
    """An int (not a bool) in ``[lo, hi]``."""
    words = (f"an int in [{lo}, {hi:_}]" if lo is not None and hi is not None
             else f"an int >= {lo}" if lo is not None else "an int")
    return Annotated[StrictInt, Field(ge=lo, le=hi, json_schema_extra=_rule(words, "int"))]


#: True or False (not 0 or 1).
BOOL = Annotated[StrictBool, Field(json_schema_extra=_rule("True or False"))]


def choice(values: tuple[Any, ...]) -> Any:
    """One of ``values``."""
    return Annotated[Literal[values],  # type: ignore[valid-type]
                     Field(json_schema_extra=_rule(f"one of {list(values)}"))]


def checked(check: Callable[[Any], Any], words: str) -> Any:
    """Any value that ``check`` accepts (it raises ``ValueError`` otherwise)."""
    return Annotated[Any, AfterValidator(check), Field(json_schema_extra=_rule(words))]


def kwargs_model(name: str, fields: Mapping[str, Any]) -> type[BaseModel]:
    """A frozen model of optional keyword arguments ``{key: type}`` that refuses other keys
    (what was given: ``model_dump(exclude_unset=True)``)."""
    from pydantic import create_model

    return create_model(name, __config__=FROZEN,
                        **{key: (kind, None) for key, kind in fields.items()})


def rule_of(model: type[BaseModel], key: str) -> tuple[str, str] | None:
    """The allowed values of ``model``'s field ``key`` in words and their kind (``"real"``,
    ``"int"`` or ``""``); None: none declared."""
    info = model.model_fields.get(key)
    if info is None:
        return None
    for meta in (info, *info.metadata):
        extra = getattr(meta, "json_schema_extra", None)
        if isinstance(extra, dict) and RULE in extra:
            return str(extra[RULE]), str(extra.get("kind", ""))
    return None


def one_line(exc: PydanticError, model: type[BaseModel], data: Mapping[str, Any], *,
             name: str, sep: str = ".",
             unknown: Callable[[list[str]], str] | None = None) -> ValidationError:
    """The first error of ``exc`` (validating ``data`` against ``model``) as one line.

    :param name: how the message names the model (``"TrainConfig"``, ``"--algo-kwarg"``).
    :param sep: between ``name`` and a key (``"."``; ``" "`` after a flag).
    :param unknown: the message for unknown keys (sorted; all of them), default
        ``"{name} has unknown key(s) [...]; known: [...]"``.
    """
    errors = exc.errors()
    extra = sorted(str(e["loc"][0]) for e in errors if e["type"] == "extra_forbidden")
    if extra:
        text = (unknown(extra) if unknown is not None else
                f"{name} has unknown key(s) {extra}; known: {sorted(model.model_fields)}")
        return ValidationError(name, text)
    err = errors[0]
    key = str(err["loc"][0]) if err["loc"] else ""
    field = f"{name}{sep}{key}" if key else name
    value = data.get(key, err.get("input"))
    cause = (err.get("ctx") or {}).get("error")
    if err["type"] == "value_error" and isinstance(cause, ValueError) and \
            str(cause).startswith(field):  # a check that names the field itself
        return ValidationError(field, str(cause))
    rule = rule_of(model, key)
    if rule is None:
        if err["type"] == "value_error" and cause is not None:
            return ValidationError(field, f"{field} {cause}")
        rule = (err["msg"].replace("Input should be ", ""), "")
    words, kind = rule
    known = is_real(value) if kind == "real" else is_integer(value) if kind == "int" else True
    note = "" if known or value is None else f" of type {type(value).__name__}"
    return ValidationError(field, f"{field} must be {words}, got {value!r}{note}")
