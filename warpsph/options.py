"""The kinds of the command line's option values (warpsph.cli): each reads an option's text and
checks it, so that a bad value is refused by argparse, by name, before any work::

    warpsph run: error: --checkpoint-every '0': allowed: an integer >= 1

A kind is argparse's ``type=``; ``kind.allowed`` says what it takes and ``kind.edges`` which of
the edge values (zero, negative, NaN, infinite, empty) its type can be given, which the tests try
on every option of the parser (tests/test_option_registry.py).
"""

import argparse
import math
import os
import re
import tempfile

EDGES = ("0", "-1", "nan", "inf", "")  # zero, negative, NaN, infinite, empty
MOVIES = (".mp4", ".gif")  # the movie formats of ``warpsph render``, by extension (else a folder of PNGs)
PIXELS = (16, 8192)  # the smallest and largest side of a rendered frame [pixels]


class Kind:
    """An option's kind: ``kind(text)`` is the option's value, or an argparse.ArgumentTypeError
    that names the text and what is allowed."""

    allowed = ""
    edges = ("",)  # those of EDGES its type can be given: a path can be empty, not negative

    def __call__(self, text: str):
        return self.read(text)

    def refuse(self, text: str, reason: str = ""):
        raise argparse.ArgumentTypeError(f"{text!r}: {reason + '; ' if reason else ''}allowed: {self.allowed}")

    def __repr__(self):  # argparse names a kind in its messages by its repr
        return type(self).__name__


class Count(Kind):
    """An integer >= ``low``."""

    edges = EDGES

    def __init__(self, low: int = 1):
        self.low = low
        self.allowed = f"an integer >= {low}"

    def read(self, text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            self.refuse(text)
        if value < self.low:
            self.refuse(text)
        return value


class Counts(Kind):
    """Comma-separated integers >= 1, each written as an integer or as a float of an integer (1e5)."""

    edges = EDGES
    allowed = "comma-separated integers >= 1 (such as 1e4,1e5)"

    def read(self, text: str) -> list:
        try:
            values = [float(t) for t in text.split(",")]
        except ValueError:
            self.refuse(text)
        if not all(math.isfinite(v) and v.is_integer() and v >= 1 for v in values):
            self.refuse(text)
        return [int(v) for v in values]


class Pixels(Kind):
    """An image size WIDTHxHEIGHT [pixels]."""

    edges = EDGES
    allowed = f"WIDTHxHEIGHT, e.g. 1280x720, each an integer from {PIXELS[0]} to {PIXELS[1]}"

    def read(self, text: str) -> tuple:
        match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
        if match is None:
            self.refuse(text, "expected WIDTHxHEIGHT")
        size = tuple(int(v) for v in match.groups())
        if not all(PIXELS[0] <= v <= PIXELS[1] for v in size):
            self.refuse(text)
        return size


class Frames(Kind):
    """Frame indices START:STOP (Python slice bounds, either left out: from the first, to the last)."""

    edges = EDGES
    allowed = "START:STOP, integers >= 0 with START < STOP, either left out (such as 10: or :50)"

    def read(self, text: str) -> str:
        match = re.fullmatch(r"(\d*):(\d*)", text.strip())
        if match is None or all(match.groups()) and int(match[1]) >= int(match[2]):
            self.refuse(text)
        return text.strip()


class Device(Kind):
    """A Warp device name: cpu, cuda or cuda:N (whether it is on this machine is checked after Warp
    starts: warpsph.cli.check_device)."""

    edges = EDGES
    allowed = "cpu, cuda or cuda:N"

    def read(self, text: str) -> str:
        if re.fullmatch(r"cpu|cuda(:\d+)?", text) is None:
            self.refuse(text)
        return text


def writable_folder(path: str) -> str:
    """Why the folder ``path`` cannot be written in or made ('' when it can): a file in its way,
    or its nearest existing folder not writable (tried with a temporary file)."""
    full = os.path.abspath(path)
    if os.path.exists(full) and not os.path.isdir(full):
        return f"{full} is a file, not a folder"
    existing = full
    while not os.path.exists(existing):
        existing = os.path.dirname(existing)
    if not os.path.isdir(existing):
        return f"{existing} is a file, not a folder"
    try:
        tempfile.TemporaryFile(dir=existing).close()
    except OSError as exc:
        return f"cannot write in {existing} ({exc.strerror})"
    return ""


class Folder(Kind):
    """An output folder: one that exists and is writable, or can be made (it is made when the first
    file is written)."""

    allowed = "a folder that is writable or can be made"

    def read(self, text: str) -> str:
        if not text.strip():
            self.refuse(text)
        reason = writable_folder(text)
        if reason:
            self.refuse(text, reason)
        return text


class OutputFile(Kind):
    """An output file with one of ``extensions``, in a folder that is writable or can be made;
    with ``folder``, a path without an extension is a folder of files instead."""

    def __init__(self, extensions: tuple, folder: str = ""):
        self.extensions, self.folder = extensions, folder
        self.allowed = " or ".join(f"NAME{e}" for e in extensions) + (f", or a folder ({folder})" if folder else "")

    def read(self, text: str) -> str:
        if not text.strip():
            self.refuse(text)
        extension = os.path.splitext(text.rstrip("/"))[1].lower()
        if extension not in self.extensions and not (self.folder and not extension):
            self.refuse(text, f"{extension or 'no extension'} is not a format this writes")
        where = text if extension not in self.extensions else os.path.dirname(os.path.abspath(text))
        if extension in self.extensions and os.path.isdir(text):
            self.refuse(text, f"{os.path.abspath(text)} is a folder")
        reason = writable_folder(where)
        if reason:
            self.refuse(text, reason)
        return text


class InputFile(Kind):
    """A file to read that exists."""

    allowed = "an existing file"

    def read(self, text: str) -> str:
        if not os.path.isfile(text):
            self.refuse(text, "no such file" if not os.path.exists(text) else "not a file")
        return text
