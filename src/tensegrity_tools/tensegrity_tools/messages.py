"""Conversion between ROS 2 messages and plain Python data (dicts, lists, numbers).

The stand-in for ``rosidl_runtime_py`` (not on the package index) used by the command-line
tools: ``tensegrity-topic pub`` fills a message from YAML, ``echo`` prints one as YAML or
JSON. Works on any rosidl-generated Python message class.
"""

from __future__ import annotations

import array
import importlib
from typing import Any

import numpy as np

__all__ = ['import_type', 'message_to_data', 'data_to_message', 'type_name']


def import_type(name: str) -> type:
    """Return the message or service class named ``pkg/msg/Name`` (or ``pkg/Name``).

    Raises
    ------
    ValueError
        If the name is malformed or the type cannot be imported.
    """
    parts = name.strip().split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or parts[1] not in ('msg', 'srv', 'action') or not all(parts):
        raise ValueError(f"type name {name!r} is not of the form 'package/msg/Name'")
    package, kind, cls_name = parts
    try:
        module = importlib.import_module(f'{package}.{kind}')
        return getattr(module, cls_name)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f'cannot import type {name!r}: {exc}') from exc


def type_name(msg_or_cls: Any) -> str:
    """Return ``pkg/msg/Name`` for a message instance or class."""
    cls = msg_or_cls if isinstance(msg_or_cls, type) else type(msg_or_cls)
    package = cls.__module__.split('.')[0]
    return f'{package}/msg/{cls.__name__}'


def _is_message(value: Any) -> bool:
    return hasattr(type(value), 'get_fields_and_field_types')


def message_to_data(msg: Any) -> Any:
    """Convert a message (recursively) to dicts, lists and Python scalars."""
    if _is_message(msg):
        return {
            field: message_to_data(getattr(msg, field))
            for field in type(msg).get_fields_and_field_types()
        }
    if isinstance(msg, (list, tuple, array.array, np.ndarray)):
        return [message_to_data(v) for v in msg]
    if isinstance(msg, np.generic):
        return msg.item()
    if isinstance(msg, bytes):
        return list(msg)
    return msg


def data_to_message(cls: type, data: Any) -> Any:
    """Build a message of class ``cls`` from a dict (missing fields keep their defaults).

    Raises
    ------
    ValueError
        If the dict names a field the type does not have, or a value has the wrong type.
    """
    msg = cls()
    if data is None:
        return msg
    if not isinstance(data, dict):
        raise ValueError(f'{cls.__name__} needs a mapping of field names, got {data!r}')
    fields = cls.get_fields_and_field_types()
    for key, value in data.items():
        if key not in fields:
            raise ValueError(f"{cls.__name__} has no field {key!r} (fields: {', '.join(fields)})")
        current = getattr(msg, key)
        try:
            setattr(msg, key, _convert(current, fields[key], value))
        except (TypeError, ValueError, AssertionError) as exc:
            raise ValueError(f'{cls.__name__}.{key}: {exc}') from exc
    return msg


def _convert(current: Any, field_type: str, value: Any) -> Any:
    if _is_message(current):
        return data_to_message(type(current), value)
    if field_type.startswith('sequence<') or field_type.endswith(']'):
        element = field_type[len('sequence<') : -1] if field_type.startswith('sequence<') else ''
        if '/' in element:
            cls = import_type(element.split(',')[0])
            return [data_to_message(cls, v) for v in value]
        return _sequence_values(element, value)
    return _scalar(field_type, value)


def _sequence_values(element: str, value: Any) -> Any:
    if not isinstance(value, (list, tuple)):
        raise ValueError(f'expected a list, got {value!r}')
    if any(t in element for t in ('double', 'float')):
        return [float(v) for v in value]
    if 'int' in element or 'octet' in element:
        return [int(v) for v in value]
    return list(value)


def _scalar(field_type: str, value: Any) -> Any:
    if field_type in ('double', 'float'):
        return float(value)
    if 'int' in field_type or field_type in ('octet', 'byte'):
        if isinstance(value, bool) or not float(value).is_integer():
            raise ValueError(f'expected an integer, got {value!r}')
        return int(value)
    if field_type == 'boolean':
        if not isinstance(value, bool):
            raise ValueError(f'expected true or false, got {value!r}')
        return value
    if field_type.startswith('string'):
        return str(value)
    return value
