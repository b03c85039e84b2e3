"""The sim shell's file commands (ls, find, cat, write, mv, rename) over the file manager's tree.

The tree is ``state.v["fm.tree"]``: folder key (``Home``, ``Documents``, ``Documents/Archive``) -> its
entries. A path is resolved against the home folder and refused if it leaves it.
"""

from __future__ import annotations

import math
from typing import Any, Callable

from alpha_trace.envs.sim.shell_types import ShellError, Usage, arity
from alpha_trace.envs.sim.state import SimState

__all__ = ["FILE_COMMANDS", "resolve", "OUTSIDE"]

OUTSIDE = "is outside the desktop's file tree: paths start at the home folder, e.g. ~/Documents/notes.txt"
Entry = dict[str, Any]


def _tree(state: SimState) -> dict[str, list[Entry]]:
    tree = state.v.get("fm.tree")
    if not isinstance(tree, dict):
        raise ShellError("this desktop keeps no files (the task's application has no file tree)")
    return tree


def resolve(path: str) -> list[str]:
    """The parts of ``path`` below the home folder; Usage for a path that leaves it."""
    text = path.strip()
    if not text:
        raise Usage("an empty path")
    if text == "~" or text.startswith("~/"):
        text = text[1:].lstrip("/")
    elif text.startswith("/") or text.startswith("~"):
        raise Usage(f"{path!r} {OUTSIDE}")
    parts: list[str] = []
    for part in text.split("/"):
        if part in ("", "."):
            continue
        if part == "..":
            if not parts:
                raise Usage(f"{path!r} {OUTSIDE}")
            parts.pop()
        else:
            parts.append(part)
    return parts


def _key(parts: list[str]) -> str:
    return "/".join(parts) if parts else "Home"


def _shown(parts: list[str]) -> str:
    return "~/" + "/".join(parts) if parts else "~"


def _folder(state: SimState, parts: list[str], path: str) -> list[Entry]:
    tree = _tree(state)
    if _key(parts) not in tree:
        raise ShellError(f"{path}: no such folder")
    return tree[_key(parts)]


def _entry(state: SimState, path: str) -> tuple[list[str], list[Entry], Entry]:
    parts = resolve(path)
    if not parts:
        raise ShellError(f"{path}: is the home folder, not a file")
    entries = _folder(state, parts[:-1], _shown(parts[:-1]))
    found = next((e for e in entries if e["name"] == parts[-1]), None)
    if found is None:
        raise ShellError(f"{path}: no such file or folder")
    return parts, entries, found


def _line(entry: Entry) -> str:
    if entry["folder"]:
        return f"{entry['name']}/"
    return f"{entry['name']}  {entry['size']}  {entry['modified']}"


def ls(state: SimState, args: list[str]) -> str:
    arity(args, 0, 1)
    path = args[0] if args else "~"
    parts = resolve(path)
    if _key(parts) in _tree(state):
        entries = sorted(_folder(state, parts, path), key=lambda e: (not e["folder"], str(e["name"]).lower()))
        return "\n".join(_line(e) for e in entries) or f"({_shown(parts)} is empty)"
    return _line(_entry(state, path)[2])


def find(state: SimState, args: list[str]) -> str:
    arity(args, 1)
    needle = args[0].strip().lower()
    if not needle:
        raise Usage("an empty name")
    hits = []
    for key, entries in sorted(_tree(state).items()):
        base = [] if key == "Home" else key.split("/")
        hits += [_shown(base + [str(e["name"])]) for e in entries if needle in str(e["name"]).lower()]
    return "\n".join(hits) if hits else f"(nothing named like {args[0]!r})"


def cat(state: SimState, args: list[str]) -> str:
    arity(args, 1)
    _parts, _entries, entry = _entry(state, args[0])
    if entry["folder"]:
        raise ShellError(f"{args[0]}: is a folder (use ls)")
    if "text" in entry:
        return str(entry["text"])
    return f"({entry['name']}: {entry['size']}, modified {entry['modified']}; its content is not text)"


def write(state: SimState, args: list[str]) -> str:
    arity(args, 2)
    parts = resolve(args[0])
    if not parts:
        raise Usage("write takes a file path, not the home folder")
    entries = _folder(state, parts[:-1], _shown(parts[:-1]))
    _check_name(parts[-1])
    old = next((e for e in entries if e["name"] == parts[-1]), None)
    if old is not None and old["folder"]:
        raise ShellError(f"{args[0]}: is a folder")
    size = f"{max(1, math.ceil(len(args[1].encode('utf-8')) / 1024))} kB"
    new = {"name": parts[-1], "size": size, "modified": "Today", "folder": False, "text": args[1]}
    if old is not None:
        old.update(new)
        return f"wrote {_shown(parts)} ({len(args[1])} characters, replaced)"
    entries.append(new)
    return f"wrote {_shown(parts)} ({len(args[1])} characters, new file)"


def mv(state: SimState, args: list[str]) -> str:
    arity(args, 2)
    parts, source, entry = _entry(state, args[0])
    target = resolve(args[1])
    tree = _tree(state)
    if _key(target) in tree:  # into an existing folder, keeping the name
        folder, name = target, str(entry["name"])
    else:
        folder, name = target[:-1], target[-1]
        _check_name(name)
    moved_to = _key(folder + [name])
    if entry["folder"] and (moved_to == _key(parts) or moved_to.startswith(_key(parts) + "/")):
        raise ShellError(f"{args[0]}: cannot move a folder into itself")
    dest = _folder(state, folder, _shown(folder))
    if any(e["name"] == name for e in dest):
        raise ShellError(f"{_shown(folder + [name])}: already exists")
    source.remove(entry)
    entry["name"] = name
    dest.append(entry)
    if entry["folder"]:
        _move_subtree(tree, _key(parts), _key(folder + [name]))
    _forget_selection(state, str(parts[-1]))
    return f"moved {_shown(parts)} to {_shown(folder + [name])}"


def rename(state: SimState, args: list[str]) -> str:
    arity(args, 2)
    parts, entries, entry = _entry(state, args[0])
    new = args[1].strip()
    _check_name(new)
    if new != entry["name"] and any(e["name"] == new for e in entries):
        raise ShellError(f"{_shown(parts[:-1] + [new])}: already exists")
    old = str(entry["name"])
    entry["name"] = new
    if entry["folder"]:
        _move_subtree(_tree(state), _key(parts), _key(parts[:-1] + [new]))
    if state.v.get("fm.sel") == old:
        state.v["fm.sel"] = new
    return f"renamed {_shown(parts)} to {new}"


def _check_name(name: str) -> None:
    if not name.strip():
        raise Usage("an empty file name")
    if "/" in name:
        raise Usage(f"{name!r}: a file name cannot contain '/'")


def _move_subtree(tree: dict[str, list[Entry]], old: str, new: str) -> None:
    for key in [k for k in tree if k == old or k.startswith(old + "/")]:
        tree[new + key[len(old):]] = tree.pop(key)


def _forget_selection(state: SimState, name: str) -> None:
    if state.v.get("fm.sel") == name:
        state.v["fm.sel"] = ""


FILE_COMMANDS: dict[str, tuple[Callable[[SimState, list[str]], str], str]] = {
    "ls": (ls, "ls [PATH]                    list a folder (default ~)"),
    "find": (find, "find NAME                    every file or folder whose name contains NAME"),
    "cat": (cat, "cat FILE                     print a file"),
    "write": (write, "write FILE TEXT              create or replace a file holding TEXT"),
    "mv": (mv, "mv PATH DEST                 move into the folder DEST, or to the new path DEST"),
    "rename": (rename, "rename PATH NEW_NAME         rename a file or folder where it is"),
}
