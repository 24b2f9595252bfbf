"""Decodes every message of a twinworm MCAP log with the PyPI readers alone: ``mcap`` for
the file, ``json`` for the JSON channels and ``mcap-protobuf-support`` for the protobuf
samples (from the ``FileDescriptorSet`` in their schema, as Foxglove does). No twinworm code
is involved, so the tests that use it check the log against independent decoders."""

from __future__ import annotations

import json
from typing import Any, Callable, Dict, Iterable, Iterator, Optional, Tuple

from mcap_protobuf.decoder import DecoderFactory

#: The decoder of protobuf channels.
PROTOBUF = DecoderFactory()


def proto_dict(message: Any) -> Dict[str, Any]:
    """A protobuf message as a dict keyed by field name: enums by their value names, an
    absent ``optional`` field as None (proto3 leaves a field at its default off the wire)."""
    out: Dict[str, Any] = {}
    for field in message.DESCRIPTOR.fields:
        if field.has_presence and not message.HasField(field.name):
            out[field.name] = None
            continue
        value = getattr(message, field.name)
        if field.enum_type is not None:
            value = field.enum_type.values_by_number[value].name
        out[field.name] = value
    return out


def decoded(records: Iterable[Tuple[Any, Any, Any]]) -> Iterator[Tuple[Any, Any, Any, Dict[str, Any]]]:
    """``(schema, channel, message, body)`` for each ``(schema, channel, message)`` of an
    ``mcap`` reader's ``iter_messages``: the body decoded by the channel's encoding."""
    decoders: Dict[int, Callable[[bytes], Any]] = {}
    for schema, channel, message in records:
        if channel.message_encoding == "json":
            body = json.loads(message.data)
        elif channel.message_encoding == "protobuf":
            decoder: Optional[Callable[[bytes], Any]] = decoders.get(channel.id)
            if decoder is None:
                decoder = PROTOBUF.decoder_for(channel.message_encoding, schema)
                assert decoder is not None, f"{channel.topic}: no protobuf decoder"
                decoders[channel.id] = decoder
            body = proto_dict(decoder(message.data))
        else:
            raise AssertionError(f"{channel.topic}: encoding {channel.message_encoding}")
        yield schema, channel, message, body


def schema_fields(schema: Any) -> set:
    """The top-level field names a channel's schema declares: a JSON schema's properties, or
    the fields of the protobuf message named by the schema."""
    if schema.encoding == "jsonschema":
        return set(json.loads(schema.data)["properties"])
    assert schema.encoding == "protobuf", schema.encoding
    from google.protobuf import descriptor_pb2, descriptor_pool

    files = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
    pool = descriptor_pool.DescriptorPool()
    for f in files.file:
        pool.Add(f)
    return {f.name for f in pool.FindMessageTypeByName(schema.name).fields}
