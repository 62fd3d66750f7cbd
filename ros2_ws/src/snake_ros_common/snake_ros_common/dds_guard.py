"""The run's DDS partition: only the run's own writers reach the run's readers.

A run gets a fresh random partition name. Every reader of the run's topics (topics.TOPICS)
is in that partition alone; every writer is in it and in the default partition ''. DDS matches
a writer with a reader only when they share a partition, so a publisher that does not know the
name (``ros2 topic pub``, a stray node, a second run) is never matched with the run's nodes:
none of its messages is delivered, however early or well-formed. Tools outside the run
(RViz, ``ros2 topic echo``, Foxglove, a test's probe) read in the default partition and still
see every writer of the run. The graph still lists the foreign writer, so the run's publisher
watch (discovery.PublisherWatch) makes the run not clean as before.

How: Fast DDS XML profiles named after each topic's fully qualified name, which rmw_fastrtps
loads for the endpoint of that topic (``get_datawriter_qos_from_profile(topic_name)``), with
Fast DDS's endpoint property ``partitions`` (';'-separated, '' first for the default). Given to
the run's processes by ``FASTRTPS_DEFAULT_PROFILES_FILE`` (Fast DDS 2.x; ``FASTDDS_...`` for
3.x). Measured with the wheels' Fast DDS 2.14: tests/test_graph_trust.py.

What it is not: authentication. DDS discovery announces partition names in clear, so a
participant that reads the discovery traffic can join; DDS Security (SROS2) is that defence,
and these wheels' Fast DDS has no security plugins (README). Other RMWs ignore the profiles:
the guard is then off, and the run says so (``dds_guard`` in the summary).
"""

from __future__ import annotations

import os
import secrets
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

from snake_model.fields import FIELDS

from snake_ros_common.topics import TOPICS, resolve

__all__ = ["GUARDS", "PROFILE_ENV", "GuardError", "guard_env", "guard_state", "guard_xml",
           "new_partition", "run_guard"]

GUARDS = FIELDS["dds_guard"].choices  # the run field's choices: 'partition', 'none'
PROFILE_ENV = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
FASTDDS_NS = "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"
_FASTRTPS_RMWS = ("", "rmw_fastrtps_cpp", "rmw_fastrtps_dynamic_cpp")


class GuardError(ValueError):
    """The guard cannot be set up (an unreadable profile file of the user's)."""


def new_partition() -> str:
    """A fresh partition name: 128 random bits."""
    return "snake-run-" + secrets.token_hex(16)


def _profile(parent: ET.Element, tag: str, name: str, value: str) -> None:
    """Set property ``partitions`` = ``value`` on profile ``tag`` named ``name`` of ``parent``
    (the user's profile of that name kept, with the property added)."""
    q = f"{{{FASTDDS_NS}}}" if parent.tag.startswith("{") else ""
    prof = next((p for p in parent.findall(f"{q}{tag}") if p.get("profile_name") == name), None)
    if prof is None:
        prof = ET.SubElement(parent, f"{q}{tag}", profile_name=name)
    policy = prof.find(f"{q}propertiesPolicy")
    if policy is None:
        policy = ET.SubElement(prof, f"{q}propertiesPolicy")
    props = policy.find(f"{q}properties")
    if props is None:
        props = ET.SubElement(policy, f"{q}properties")
    for p in list(props.findall(f"{q}property")):
        if (p.findtext(f"{q}name") or "").strip() == "partitions":
            props.remove(p)
    p = ET.SubElement(props, f"{q}property")
    ET.SubElement(p, f"{q}name").text = "partitions"
    ET.SubElement(p, f"{q}value").text = value


def guard_xml(partition: str, namespace: str = "", base: str | None = None) -> str:
    """The Fast DDS profiles XML of the guard: for every topic of the table under
    ``namespace``, readers in ``partition`` only, writers in '' and ``partition``; merged into
    the user's profiles XML ``base`` where given (its other profiles kept)."""
    if not partition or ";" in partition:
        raise GuardError(f"partition must be a non-empty name without ';'; got {partition!r}")
    if base is None:
        root = ET.Element("dds", xmlns=FASTDDS_NS)
        profiles = ET.SubElement(root, "profiles")
    else:
        ET.register_namespace("", FASTDDS_NS)
        try:
            root = ET.fromstring(base)
        except ET.ParseError as exc:
            raise GuardError(f"the DDS profiles file is not XML: {exc}") from None
        q = f"{{{FASTDDS_NS}}}" if root.tag.startswith("{") else ""
        profiles = root if root.tag == f"{q}profiles" else root.find(f"{q}profiles")
        if profiles is None:
            profiles = ET.SubElement(root, f"{q}profiles")
    for topic in TOPICS:
        name = resolve(topic, namespace)
        _profile(profiles, "data_writer", name, f";{partition}")
        _profile(profiles, "data_reader", name, partition)
    return ET.tostring(root, encoding="unicode")


def guard_state(environ: dict) -> str:
    """'partition' when the processes of ``environ`` run Fast DDS (which reads the profiles),
    else 'none: <why>'."""
    rmw = environ.get("RMW_IMPLEMENTATION", "")
    if rmw not in _FASTRTPS_RMWS:
        return f"none: RMW_IMPLEMENTATION={rmw} does not read Fast DDS profiles"
    return "partition"


def guard_env(folder: Path, namespace: str = "", environ: dict | None = None,
              partition: str | None = None) -> dict[str, str]:
    """The environment variables that put a run's processes in a new partition: the profiles
    file is written to ``folder`` (readable by this user only), the user's own profiles file
    (``environ``'s FASTRTPS_/FASTDDS_DEFAULT_PROFILES_FILE) merged into it."""
    environ = dict(os.environ if environ is None else environ)
    base = None
    user = next((environ[k] for k in PROFILE_ENV if environ.get(k)), None)
    if user:
        try:
            base = Path(user).read_text()
        except OSError as exc:
            raise GuardError(f"the DDS profiles file {user} cannot be read: "
                             f"{exc.strerror}") from None
    text = guard_xml(partition or new_partition(), namespace, base)
    path = Path(folder) / "dds_guard.xml"
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write('<?xml version="1.0" encoding="UTF-8" ?>\n' + text + "\n")
    return {k: str(path) for k in PROFILE_ENV}


def run_guard(requested: str, namespace: str = "", environ: dict | None = None,
              folder: Path | None = None) -> tuple[str, dict[str, str]]:
    """(the guard that holds, the environment variables that set it up) for a run asking for
    ``requested`` (one of GUARDS, checked with the node parameters): 'partition' and the
    profiles' variables (the file in ``folder``; None: a new temporary folder), or 'none' /
    'none: <why>' and {} where it was not asked for or the RMW does not read the profiles."""
    environ = dict(os.environ if environ is None else environ)
    state = guard_state(environ) if requested == "partition" else "none"
    if state != "partition":
        return state, {}
    folder = Path(tempfile.mkdtemp(prefix="snake-dds-guard-")) if folder is None else folder
    return state, guard_env(folder, namespace, environ)
