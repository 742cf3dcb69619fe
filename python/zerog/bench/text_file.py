"""Reading a user's text input file (a URDF, a gains file) with one kind of error for every
way it can fail."""
from __future__ import annotations

from pathlib import Path
from typing import Type


def read_text_file(path: Path, what: str, error: Type[Exception]) -> str:
    """The text of ``path``; ``error`` naming ``what`` and the path when it does not exist, cannot
    be read or is not text."""
    if not path.is_file():
        raise error(f"{what} {str(path)!r} does not exist")
    try:
        return path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise error(f"{what} {str(path)!r} cannot be read as text: {e}") from None
