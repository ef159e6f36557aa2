#!/usr/bin/env python3
"""Reads every file under the given folders with a strict parser and fails on the first
that does not parse: JSON without NaN or Infinity, CSV (RFC 4180) with every row as wide
as its header, YAML, LaTeX tabulars whose rows have as many cells as columns, PNG with a
valid header, SVG as XML, PDF with its header and trailer, text as UTF-8. Prints one line
per kind with the count of files read. Files it does not know fail too, so that a new
output cannot slip past it."""
import csv
import json
import os
import re
import struct
import sys
import xml.etree.ElementTree as ET

import yaml

SKIP_DIRS = {"cache"}  # binary sample records, checked by their own reader (record_cache.cpp)
# Hidden files are the run's machinery, not its output: .lock (the run folder's lock).
BINARY = {".fcm"}       # model files: a YAML header and binary tensors (model_file.cpp)


def reject_constant(name):
    raise ValueError(f"non-standard JSON constant {name}")


def check_json(path):
    with open(path, encoding="utf-8") as f:
        json.load(f, parse_constant=reject_constant)


def check_csv(path):
    with open(path, encoding="utf-8", newline="") as f:
        rows = list(csv.reader(f, strict=True))
    if not rows:
        raise ValueError("empty")
    width = len(rows[0])
    for n, row in enumerate(rows[1:], start=2):
        if rows[0][0] == "table" and row[0] == "table":  # tables.csv: each table starts with its header
            width = len(row)
        elif len(row) != width:
            raise ValueError(f"row {n} has {len(row)} cells, the header {width}")


def check_yaml(path):
    with open(path, encoding="utf-8") as f:
        list(yaml.safe_load_all(f))


def unescaped(line, char):
    return len(re.findall(r"(?<!\\)" + re.escape(char), line))


def check_tex(path):
    columns = None
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, start=1):
            line = line.rstrip("\n")
            if line.startswith("%"):
                continue
            if unescaped(line, "{") != unescaped(line, "}"):
                raise ValueError(f"line {n}: unbalanced braces")
            m = re.match(r"\\begin\{tabular\}\{([lrc]+)\}", line)
            if m:
                columns = len(m.group(1))
            elif line.endswith("\\\\") and columns is not None:
                cells = unescaped(line, "&") + 1
                if cells != columns:
                    raise ValueError(f"line {n}: {cells} cells in a tabular of {columns} columns")
                for char in "$#_%":
                    if unescaped(line, char):
                        raise ValueError(f"line {n}: unescaped {char}")
                for char in "^~":
                    if char in line:
                        raise ValueError(f"line {n}: a bare {char}")
            elif line == "\\end{tabular}":
                columns = None


def check_png(path):
    with open(path, "rb") as f:
        head = f.read(33)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        raise ValueError("not a PNG")
    width, height = struct.unpack(">II", head[16:24])
    if width < 400 or height < 300:
        raise ValueError(f"{width} x {height} pixels")


def check_svg(path):
    root = ET.parse(path).getroot()
    if not root.tag.endswith("svg"):
        raise ValueError(f"root element {root.tag}")


def check_pdf(path):
    with open(path, "rb") as f:
        data = f.read()
    if not data.startswith(b"%PDF-") or b"%%EOF" not in data[-64:]:
        raise ValueError("not a whole PDF")


def check_text(path):
    with open(path, encoding="utf-8") as f:
        f.read()


CHECKS = {".json": check_json, ".csv": check_csv, ".yaml": check_yaml, ".tex": check_tex, ".png": check_png,
          ".svg": check_svg, ".pdf": check_pdf, ".md": check_text, ".txt": check_text}


def main(folders):
    counts = {}
    for folder in folders:
        for root, dirs, files in os.walk(folder):
            dirs[:] = [d for d in dirs if d not in SKIP_DIRS]
            for name in sorted(files):
                if name.startswith("."):
                    continue
                path = os.path.join(root, name)
                ext = os.path.splitext(name)[1]
                if ext in BINARY:
                    continue
                if ext not in CHECKS:
                    sys.exit(f"{path}: no strict reader for {ext or 'files without an extension'}")
                try:
                    CHECKS[ext](path)
                except Exception as e:  # every failure is the file's
                    sys.exit(f"{path}: {e}")
                counts[ext] = counts.get(ext, 0) + 1
    if not counts:
        sys.exit("no file read")
    print("parsed strictly: " + ", ".join(f"{n} {ext}" for ext, n in sorted(counts.items())))


if __name__ == "__main__":
    main(sys.argv[1:])
