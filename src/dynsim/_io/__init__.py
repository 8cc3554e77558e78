"""Safe I/O (bottom layer): atomic files, output folders, strict YAML, guarded XML.

One module per concern: :mod:`~dynsim._io.files` (atomic writes, JSON, XML, a quiet C
stderr), :mod:`~dynsim._io.output` (output folders that never lose a user's file) and
:mod:`~dynsim._io.yaml_reader` (``yaml.safe_load`` that refuses duplicate keys and alias
bombs).
"""

from dynsim._io.files import (
    atomic_write_bytes,
    atomic_write_text,
    captured_stderr,
    file_stamp,
    json_ready,
    parse_xml,
    safe_filename,
    to_json,
)
from dynsim._io.output import OUTPUT_MARKER, atomic_directory, check_output_folder
from dynsim._io.yaml_reader import MAX_YAML_VALUES, load_yaml_text, read_yaml

__all__ = [
    "MAX_YAML_VALUES",
    "OUTPUT_MARKER",
    "atomic_directory",
    "atomic_write_bytes",
    "atomic_write_text",
    "captured_stderr",
    "check_output_folder",
    "file_stamp",
    "json_ready",
    "load_yaml_text",
    "parse_xml",
    "read_yaml",
    "safe_filename",
    "to_json",
]
