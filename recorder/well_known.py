"""Constants of the trace file format: schema version, profile, topics, names and encodings."""

from __future__ import annotations

__all__ = [
    "SCHEMA_VERSION",
    "SUPPORTED_SCHEMA_VERSIONS",
    "PROFILE",
    "TOPIC_PREFIX",
    "SCHEMA_PREFIX",
    "RUN_METADATA",
    "TABLE_PREFIX",
    "MESSAGE_ENCODING",
    "SCHEMA_ENCODING",
    "PNG",
    "FOXGLOVE_IMAGE_TOPIC",
    "FOXGLOVE_IMAGE_SCHEMA",
    "header_profile",
    "profile_version",
    "topic_of",
    "kind_of_topic",
]

# Bump when a change to the file layout or the event JSON would mislead an older reader.
# 2: the narrator's marked and zoomed images are derived-image recipes in the prompts, no longer
#    stored images (alpha_trace.derived); version-1 call keys hashed their pixels, so a version-1
#    trace cannot replay under this code and is refused with a hint to re-record it.
SCHEMA_VERSION = "2"
SUPPORTED_SCHEMA_VERSIONS: tuple[str, ...] = ("2",)

PROFILE = "alpha-trace"  # the header's profile is "alpha-trace/<schema version>"
TOPIC_PREFIX = "/alpha_trace/"  # one topic per event kind: /alpha_trace/LLMCalled
SCHEMA_PREFIX = "alpha_trace."  # schema names: alpha_trace.LLMCalled
RUN_METADATA = "run"  # the metadata record written from RunStarted
TABLE_PREFIX = "alpha_trace.table."  # metadata records of whole tables, written on close (recorder._tables)
MESSAGE_ENCODING = "json"
SCHEMA_ENCODING = "jsonschema"
PNG = "image/png"

FOXGLOVE_IMAGE_TOPIC = "/screenshots"
FOXGLOVE_IMAGE_SCHEMA = "foxglove.CompressedImage"


def header_profile(version: str = SCHEMA_VERSION) -> str:
    """The MCAP header profile of a trace of that schema version."""
    return f"{PROFILE}/{version}"


def profile_version(profile: str) -> str | None:
    """The schema version named by a header profile, or None when it is not an alpha-trace profile."""
    name, sep, version = profile.partition("/")
    if name != PROFILE or not sep:
        return None
    return version


def topic_of(kind: str) -> str:
    return f"{TOPIC_PREFIX}{kind}"


def kind_of_topic(topic: str) -> str | None:
    """The event kind carried on a topic, or None for a topic that is not an event topic."""
    return topic[len(TOPIC_PREFIX):] if topic.startswith(TOPIC_PREFIX) else None
