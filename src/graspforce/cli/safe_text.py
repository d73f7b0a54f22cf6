"""User text made safe for a terminal: names and paths from a grasp file are printed as given,
except for the characters that would act on the terminal instead of showing.

A grasp file's ``name`` (or its path, or a value quoted in an error) can hold ANSI escape
sequences (``\\x1b[2J`` clears the screen), a right-to-left override (U+202E reverses what
follows, so "fdp.exe" reads "exe.pdf"), newlines that forge extra output lines, or lone
surrogates that make ``print`` itself fail.  Every such character is written as a Python
escape (``\\x1b``, ``\\u202e``, ``\\n``); letters of any script, digits, punctuation,
symbols and spaces pass unchanged.
"""

from __future__ import annotations

__all__ = ["terminal_safe"]


def _escape(ch: str) -> str:
    code = ord(ch)
    if code < 0x100:
        return f"\\x{code:02x}"
    if code < 0x10000:
        return f"\\u{code:04x}"
    return f"\\U{code:08x}"


def terminal_safe(text: object) -> str:
    """``str(text)`` with every non-printable character (controls: C0, DEL, C1; formats such
    as bidi overrides; line and paragraph separators; surrogates) escaped, so it shows as
    one line of plain characters."""
    text = str(text)
    if text.isprintable():  # the common case, at C speed
        return text
    return "".join(ch if ch.isprintable() else _escape(ch) for ch in text)
