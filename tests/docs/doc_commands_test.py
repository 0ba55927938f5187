#!/usr/bin/env python3
"""Runs every shell command a page of docs/ shows, in order, as written.

Usage:
  doc_commands_test.py --build BUILD_DIR --src SOURCE_DIR DOC [--long]
  doc_commands_test.py --build BUILD_DIR --src SOURCE_DIR --fences DOC...
  doc_commands_test.py --build BUILD_DIR --src SOURCE_DIR --self-test

Every fenced block of DOC must be tagged: ```sh, ```bash or ```console hold
commands (in a console block, the lines that start with "$ "); anything else
(```text, ```json, ...) is shown, not run. The commands run from a scratch
folder laid out like a checkout (build/cli/pshield, build/bench/*,
build/python, examples, tests, data, tools, bench), with PSHIELD_MAP_PATH and
PYTHONPATH unset, in order, in one shell per page (an `export` carries on).
Each command must exit 0, or N when its line ends with a comment "# exit N".

A comment just before a block changes what happens to it:
  <!-- docs-test: long (about 6 min: the whole sweep) -->
      too long for the suite: run only with --long (docs.commands_long);
  <!-- docs-test: skip (why it never runs here) -->
      never run;
  <!-- docs-test: set NAME=VALUE -->
      NAME stands in the block for a value the reader chooses (a map, a
      scenario): the block runs with VALUE substituted for it;
  <!-- docs-test: needs TOOL -->
      skipped, saying so, when TOOL is not installed.
Several go in one comment, separated by ";".

Every command, run or not, is also checked without running it: each
`pshield` line's subcommand exists and every option it gives appears in
`pshield SUB --help` (likewise for the bench binaries and python3 scripts,
and cmake's --target in the build tree); every file it reads ships with the
repository (or is found on PSHIELD_MAP_PATH as the page sets it) or is
written by an earlier command of the page; a block that runs reads nothing
that only a block that does not run writes.
"""

import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field

FENCE = re.compile(r"^(\s*)```\s*([^`\s]*)\s*$")
MARKER = re.compile(r"^\s*<!--\s*docs-test:\s*(.*?)\s*-->\s*$")
SHELL_TAGS = {"sh", "bash", "console"}
HEREDOC = re.compile(r"<<-?\s*(['\"]?)(\w+)\1")
EXIT_COMMENT = re.compile(r"#\s*exit (\d+)\b")
PATH_LIKE = re.compile(r"\.(json|map|scen|cert|csv|md|svg|png|gif|html|pml|dot|txt|py|policy)$")
# Options whose value is a file the command writes (and, for `run` only,
# --trace; `render --trace` reads one).
OUTPUT_OPTIONS = {"-o", "--out", "--output", "--emit-jobs", "--benchmark_out"}
LINKED = ["examples", "tests", "data", "tools", "bench", "docs", "scripts"]


@dataclass
class Command:
    text: str  # as the page shows it (continuations and heredoc included)
    first: str  # the first line, without its comment, for the static checks
    line: int  # 1-based line of the page
    want: int = 0


@dataclass
class Block:
    line: int
    tag: str
    commands: list = field(default_factory=list)
    long: str = ""
    skip: str = ""
    sets: dict = field(default_factory=dict)
    needs: list = field(default_factory=list)
    skip_programs: dict = field(default_factory=dict)  # program -> why its lines never run


def strip_comment(line):
    """The line up to an unquoted '#' that starts a word."""
    quote = None
    for i, c in enumerate(line):
        if quote:
            if c == quote:
                quote = None
        elif c in "'\"":
            quote = c
        elif c == "#" and (i == 0 or line[i - 1].isspace()):
            return line[:i].rstrip(), line[i:]
    return line.rstrip(), ""


def parse_marker(text, where, errors):
    block = Block(line=0, tag="")
    items, depth, cur = [], 0, ""
    for c in text:  # ";" separates items, except inside a "(why)"
        depth += (c == "(") - (c == ")")
        if c == ";" and depth == 0:
            items.append(cur)
            cur = ""
        else:
            cur += c
    for item in (s.strip() for s in items + [cur]):
        m = re.fullmatch(r"(long|skip)\s*\((.+)\)", item)
        if m:
            setattr(block, m.group(1), m.group(2).strip())
            continue
        m = re.fullmatch(r"skip\s+([\w./-]+)\s*\((.+)\)", item)
        if m:
            block.skip_programs[m.group(1)] = m.group(2).strip()
            continue
        m = re.fullmatch(r"set\s+([A-Za-z_]\w*)=(\S+)", item)
        if m:
            block.sets[m.group(1)] = m.group(2)
            continue
        m = re.fullmatch(r"needs\s+([\w.+-]+)", item)
        if m:
            block.needs.append(m.group(1))
            continue
        errors.append(f"{where}: unknown docs-test marker item {item!r} "
                      "(long (why), skip (why), skip PROGRAM (why), set NAME=VALUE, needs TOOL)")
    return block


def parse_page(path, errors):
    """The page's fenced blocks, with their commands and markers."""
    lines = open(path, encoding="utf-8").read().split("\n")
    name = os.path.basename(path)
    blocks = []
    pending = None  # (marker block, its line)
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        marker = MARKER.match(lines[i])
        if marker:
            if pending:
                errors.append(f"{name}:{pending[1]}: a docs-test marker with no block after it")
            pending = (parse_marker(marker.group(1), f"{name}:{i + 1}", errors), i + 1)
            i += 1
            continue
        if not m:
            if pending and lines[i].strip():
                errors.append(f"{name}:{pending[1]}: a docs-test marker with no block after it")
                pending = None
            i += 1
            continue
        indent, tag = m.group(1), m.group(2)
        start = i
        body = []
        i += 1
        while i < len(lines) and not re.match(r"^\s*```\s*$", lines[i]):
            body.append(lines[i][len(indent):] if lines[i].startswith(indent) else lines[i].lstrip())
            i += 1
        if i == len(lines):
            errors.append(f"{name}:{start + 1}: a fence that is never closed")
            break
        i += 1
        block = pending[0] if pending else Block(line=0, tag="")
        pending = None
        block.line, block.tag = start + 1, tag
        if not tag:
            errors.append(f"{name}:{start + 1}: an untagged fence: tag it sh (commands) or text, json, ... "
                          "(shown, not run)")
            continue
        if tag not in SHELL_TAGS:
            if block.long or block.skip or block.sets or block.needs or block.skip_programs:
                errors.append(f"{name}:{start + 1}: a docs-test marker on a {tag} block, which never runs")
            continue
        block.commands = split_commands(body, start + 2, tag, block.sets)
        if not block.commands:
            errors.append(f"{name}:{start + 1}: a {tag} block with no command in it")
        blocks.append(block)
    if pending:
        errors.append(f"{name}:{pending[1]}: a docs-test marker with no block after it")
    return blocks


def substitute(text, sets):
    for k, v in sets.items():
        text = re.sub(r"(?<![\w$])" + re.escape(k) + r"(?!\w)", v, text)
    return text


def split_commands(body, first_line, tag, sets):
    commands = []
    j = 0
    while j < len(body):
        raw = body[j]
        line_no = first_line + j
        if tag == "console":
            if not raw.startswith("$ "):
                j += 1
                continue
            raw = raw[2:]
        code, _ = strip_comment(raw)
        if not code.strip():
            j += 1
            continue
        physical = [raw]
        first = code
        # Continuations.
        while physical[-1].rstrip().endswith("\\") and j + 1 < len(body):
            j += 1
            nxt = body[j][2:] if tag == "console" and body[j].startswith("> ") else body[j]
            physical.append(nxt)
            first = first.rstrip()[:-1] + " " + strip_comment(nxt)[0].strip()
        last_comment = strip_comment(physical[-1])[1]
        want = EXIT_COMMENT.search(last_comment)
        h = HEREDOC.search(first)
        if h:
            end = h.group(2)
            while j + 1 < len(body):
                j += 1
                physical.append(body[j])
                if body[j].strip() == end:
                    break
        commands.append(
            Command(text=substitute("\n".join(physical), sets), first=substitute(first, sets), line=line_no,
                    want=int(want.group(1)) if want else 0))
        j += 1
    return commands


class Checker:
    """Checks commands without running them (and runs `--help` to do so)."""

    def __init__(self, repo, src, page, errors, base_env):
        self.repo = repo
        self.base_env = base_env
        self.src = src
        self.page = page
        self.errors = errors
        self.env = {}  # what the page exports
        self.outputs = {}  # path -> (line, whether its block runs)
        self.help_cache = {}
        self.targets = None

    def fail(self, cmd, message):
        self.errors.append(f"{self.page}:{cmd.line}: {message}\n    {cmd.first}")

    def help_text(self, argv, env):
        key = tuple(argv)
        if key not in self.help_cache:
            try:
                p = subprocess.run(argv + ["--help"], cwd=self.repo, env=env, capture_output=True, text=True,
                                   timeout=60)
                self.help_cache[key] = (p.returncode, p.stdout + p.stderr)
            except (OSError, subprocess.TimeoutExpired) as e:
                self.help_cache[key] = (127, str(e))
        return self.help_cache[key]

    def run_env(self, assignments):
        env = dict(self.base_env)
        env.update(self.env)
        env.update(assignments)
        return env

    def map_dirs(self, assignments):
        value = assignments.get("PSHIELD_MAP_PATH", self.env.get("PSHIELD_MAP_PATH", ""))
        return [d for d in value.split(":") if d]

    def exists(self, path, assignments, by_map_path):
        if os.path.exists(os.path.join(self.repo, path)):
            return True
        if by_map_path and "/" not in path:
            return any(os.path.exists(os.path.join(self.repo, d, path)) for d in self.map_dirs(assignments))
        return False

    def written_earlier(self, path):
        for out, (line, runs) in self.outputs.items():
            if path == out or path.startswith(out.rstrip("/") + "/"):
                return line, runs
        return None

    def check_options(self, cmd, tokens, help_text, what):
        for t in tokens:
            if not t.startswith("-") or t == "-" or re.fullmatch(r"-\d.*", t):
                continue
            name = t.split("=", 1)[0]
            if not re.search(r"(?<![\w-])" + re.escape(name) + r"(?![\w-])", help_text):
                self.fail(cmd, f"{what} --help does not list the option {name}")

    def check(self, cmd, runs, missing_ok=False):
        try:
            lexer = shlex.shlex(cmd.first, posix=True, punctuation_chars=True)
            lexer.whitespace_split = True
            tokens = list(lexer)
        except ValueError as e:
            self.fail(cmd, f"the shell would not parse it: {e}")
            return
        simple = [[]]
        for t in tokens:
            if t in ("&&", "||", "|", ";", "&", "(", ")", "$(", "`"):
                simple.append([])
            else:
                simple[-1].append(t)
        for words in simple:
            if words:
                self.check_simple(cmd, words, runs, missing_ok)

    def check_simple(self, cmd, words, runs, missing_ok):
        assignments = {}
        while words and re.fullmatch(r"[A-Za-z_]\w*=.*", words[0]):
            k, v = words.pop(0).split("=", 1)
            assignments[k] = v
        args = []
        outputs = []
        inputs = []
        k = 0
        while k < len(words):
            w = words[k]
            if w in (">", ">>", "2>", "&>") and k + 1 < len(words):
                outputs.append(words[k + 1])
                k += 2
            elif w == "<" and k + 1 < len(words):
                inputs.append(words[k + 1])
                k += 2
            elif w in ("<<", "<<-") and k + 1 < len(words):
                k += 2
            else:
                args.append(w)
                k += 1
        if not args:
            return
        prog = args[0]
        env = self.run_env(assignments)
        if prog == "export":
            for a in args[1:]:
                if "=" in a:
                    n, v = a.split("=", 1)
                    self.env[n] = v
            return
        base = os.path.basename(prog)
        if "/" in prog:
            if not os.path.exists(os.path.join(self.repo, prog)):
                if not missing_ok:
                    self.fail(cmd, f"{prog} does not exist in the checkout")
                return
            argv0 = [os.path.join(self.repo, prog)]
        else:
            if shutil.which(prog, path=env["PATH"]) is None:
                if not missing_ok:
                    self.fail(cmd, f"{prog} is not installed (scripts/install-deps.sh installs what the docs use)")
                return
            argv0 = [prog]
        rest = args[1:]
        sub = []
        if base == "pshield":
            # The subcommand (and experiment's sub-subcommand).
            if not rest or rest[0].startswith("-"):
                self.fail(cmd, "pshield with no subcommand")
                return
            sub = []
            rc, text = self.help_text(argv0, env)
            # CLI11's --help answers before it looks at what follows, so a
            # subcommand is checked against the list its parent's help shows.
            while True:
                names = subcommands(text)
                if not names:
                    break
                if len(sub) == len(rest) or rest[len(sub)].startswith("-") or rest[len(sub)] not in names:
                    given = rest[len(sub)] if len(sub) < len(rest) else "nothing"
                    self.fail(cmd, f"pshield {' '.join(sub)}: no such subcommand {given} (--help lists "
                              f"{', '.join(sorted(names))})")
                    return
                sub.append(rest[len(sub)])
                rc, text = self.help_text(argv0 + sub, env)
                if rc != 0:
                    self.fail(cmd, f"pshield {' '.join(sub)} --help exits {rc}")
                    return
            self.check_options(cmd, rest[len(sub):], text, "pshield " + " ".join(sub))
        elif prog.startswith("build/bench/"):
            rc, text = self.help_text(argv0, env)
            if rc != 0:
                self.fail(cmd, f"{prog} --help exits {rc}")
                return
            self.check_options(cmd, rest, text, prog)
            for t in rest:
                if t.startswith("--benchmark_filter="):
                    p = subprocess.run(argv0 + ["--benchmark_list_tests=true", t], cwd=self.repo, env=env,
                                       capture_output=True, text=True, timeout=120)
                    if p.returncode != 0 or not p.stdout.strip():
                        self.fail(cmd, f"{t} selects no benchmark of {prog}")
        elif base.startswith("python3"):
            script = next((a for a in rest if not a.startswith("-")), None)
            if script is None or not os.path.exists(os.path.join(self.repo, script)):
                self.fail(cmd, f"python3: the script {script} does not exist in the checkout")
                return
            rc, text = self.help_text(argv0 + [script], env)
            if rc != 0 and missing_ok:
                return  # it imports what this build tree does not build
            if rc != 0:
                self.fail(cmd, f"python3 {script} --help exits {rc}: {text.strip()[-300:]}")
                return
            self.check_options(cmd, rest[rest.index(script) + 1:], text, "python3 " + script)
            rest = rest[rest.index(script) + 1:]
        elif base == "cmake":
            for a, b in zip(rest, rest[1:]):
                if a == "--target" and b not in self.build_targets():
                    self.fail(cmd, f"cmake: no CMakeLists.txt of the source tree defines the target {b}")
        # The files it names: an output option's value is written, anything
        # else that looks like a path must be there.
        prev = None
        for t in rest:
            value = t
            option = prev
            if t.startswith("-") and "=" in t:
                option, value = t.split("=", 1)
            elif t.startswith("-"):
                prev = t
                continue
            prev = None
            if option == "--cases":
                # The coordination bench's cases: names, and scenario files as file:PATH.
                inputs.extend((c[len("file:"):], False) for c in value.split(",") if c.startswith("file:"))
                continue
            is_output = option in OUTPUT_OPTIONS or (option == "--trace" and sub == ["run"])
            if is_output:
                outputs.append(value)
            elif "/" in value or PATH_LIKE.search(value):
                inputs.append((value, option in ("--map", "--scen") or PATH_LIKE.search(value) is not None))
        for item in inputs:
            path, by_map = item if isinstance(item, tuple) else (item, False)
            earlier = self.written_earlier(path)
            if earlier:
                if runs and not earlier[1]:
                    self.fail(cmd, f"reads {path}, which only the block that does not run here (line "
                              f"{earlier[0]}) writes: mark this block too")
                continue
            if not self.exists(path, assignments, by_map):
                self.fail(cmd, f"reads {path}, which neither ships with the repository nor is written by an "
                          "earlier command of the page")
        for path in outputs:
            if path.split("/")[0] in LINKED:
                self.fail(cmd, f"writes {path} into the source tree")
            self.outputs.setdefault(path, (cmd.line, runs))

    def build_targets(self):
        """The targets the source tree's CMakeLists.txt files define (whatever this build enables)."""
        if self.targets is None:
            self.targets = set()
            for root, dirs, files in os.walk(self.src):
                dirs[:] = [d for d in dirs if not d.startswith(("build", "."))]
                if "CMakeLists.txt" in files:
                    text = open(os.path.join(root, "CMakeLists.txt"), encoding="utf-8").read()
                    self.targets |= set(re.findall(r"add_(?:executable|library|custom_target)\(\s*([\w.-]+)", text))
                    self.targets |= set(re.findall(r"pshield_test_binary\(\s*([\w.-]+)", text))
        return self.targets


def subcommands(help_text):
    """The subcommands a CLI11 help text lists."""
    m = re.search(r"^Subcommands:\n((?:  \S.*\n?)+)", help_text, re.M)
    return {line.split()[0] for line in m.group(1).splitlines()} if m else set()


def scratch_env(work):
    """The environment the commands run in: a new user's, with `python3`
    the interpreter this test runs under (Debian's, the one the module is
    built for) and neither PSHIELD_MAP_PATH nor PYTHONPATH set."""
    bin_dir = os.path.join(work, "bin")
    os.makedirs(bin_dir)
    os.symlink(sys.executable, os.path.join(bin_dir, "python3"))
    env = {k: v for k, v in os.environ.items() if k not in ("PSHIELD_MAP_PATH", "PYTHONPATH")}
    env["PATH"] = bin_dir + os.pathsep + env.get("PATH", "")
    return env


def make_repo(work, src, build):
    repo = os.path.join(work, "repo")
    os.makedirs(os.path.join(repo, "build", "cli"))
    os.symlink(os.path.join(build, "cli", "pshield"), os.path.join(repo, "build", "cli", "pshield"))
    for d in ("bench", "python"):
        if os.path.isdir(os.path.join(build, d)):
            os.symlink(os.path.join(build, d), os.path.join(repo, "build", d))
    for d in LINKED:
        os.symlink(os.path.join(src, d), os.path.join(repo, d))
    return repo


def missing_tools(block, repo, env):
    missing = [t for t in block.needs if shutil.which(t, path=env["PATH"]) is None]
    for c in block.commands:
        for prog in re.findall(r"(?:^|[\s=])(build/(?:bench|python)\S*)", c.first):
            top = "/".join(prog.split("/")[:2])
            if not os.path.exists(os.path.join(repo, top)) and top + " (not built in this build tree)" not in missing:
                missing.append(top + " (not built in this build tree)")
    return missing


def say(text):
    print(text, flush=True)


def run_page(doc, src, build, long_mode, log=say):
    """Checks and runs one page; returns the list of failures."""
    errors = []
    page = os.path.relpath(doc, src) if doc.startswith(src) else os.path.basename(doc)
    blocks = parse_page(doc, errors)
    if errors:
        return errors
    if not blocks:
        return [f"{page}: no shell block (the test has nothing to run)"]
    work = tempfile.mkdtemp(prefix="doc-commands-")
    try:
        repo = make_repo(work, src, build)
        env = scratch_env(work)
        checker = Checker(repo, src, page, errors, env)
        script = ["__failures=0",
                  '__check() { if [ "$1" -ne "$2" ]; then echo "FAIL: $4: exit $1, expected $2: $3";'
                  " __failures=$((__failures + 1)); fi; }"]
        ran = 0
        for n, b in enumerate(blocks):
            why = ""
            missing = missing_tools(b, repo, env)
            if b.skip:
                why = "skipped: " + b.skip
            elif missing:
                why = "skipped, missing here: " + ", ".join(missing)
            elif b.long and not long_mode:
                why = "long, checked without running: " + b.long
            runs = not why
            for c in b.commands:
                checker.check(c, runs, missing_ok=bool(missing))
            log(f"{page}:{b.line}: {len(b.commands)} command(s), " + (why if why else "run"))
            if not runs:
                continue
            script.append(f"__t=$(date +%s%N); echo '== block {page}:{b.line}'")
            for c in b.commands:
                words = [w for w in c.first.split() if not re.fullmatch(r"[A-Za-z_]\w*=.*", w)]
                if words and words[0] in b.skip_programs:
                    log(f"{page}:{c.line}: skipped: {b.skip_programs[words[0]]}")
                    continue
                ran += 1
                script.append("echo " + shlex.quote(f"+ {c.text}"))
                script.append(c.text)
                script.append(f"__check $? {c.want} {shlex.quote(c.first)} {page}:{c.line}")
            script.append(f'echo "== block {page}:{b.line} took $(( ($(date +%s%N) - __t) / 1000000 )) ms"')
        script.append('[ "$__failures" -eq 0 ]')
        if errors:
            return errors
        if ran:
            path = os.path.join(work, "page.sh")
            with open(path, "w", encoding="utf-8") as f:
                f.write("\n".join(script) + "\n")
            t0 = time.monotonic()
            lines = []
            with subprocess.Popen(["bash", path], cwd=repo, env=env, stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True, errors="replace") as p:
                for line in p.stdout:
                    lines.append(line.rstrip("\n"))
                    if line.startswith("== block") and "took" in line:
                        log(lines[-1])
            out = "\n".join(lines)
            if p.returncode != 0:
                errors.extend(line for line in out.splitlines() if line.startswith("FAIL: "))
                log("--- the page's output (last 40 lines):")
                log("\n".join(out.splitlines()[-40:]))
                if not errors:
                    errors.append(f"{page}: the commands exited {p.returncode}")
            log(f"{page}: ran {ran} command(s) in {time.monotonic() - t0:.1f} s")
        else:
            log(f"{page}: no block runs in this mode (all checked without running)")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return errors


def check_fences(src, docs, covered):
    """Every fence of the pages is tagged, markers are well formed, and every
    page with a shell block is one some test runs."""
    errors = []
    for d in docs:
        blocks = parse_page(os.path.join(src, d), errors)
        if blocks and d not in covered:
            errors.append(f"{d}: has shell blocks ({', '.join(str(b.line) for b in blocks)}) that no test runs: "
                          "add the page to docs.commands in tests/CMakeLists.txt")
    return errors


GOOD = """\
# A page

```sh
build/cli/pshield run examples/exp1-narrow-corridor.json --episodes 1 --trace t.json --quiet
build/cli/pshield render examples/exp1-narrow-corridor.json --trace t.json \\
  -o t.svg
build/cli/pshield certify tests/data/good/blind_agents_two_apart_collide.json -o bad.cert  # exit 1: violated
cat > s.json <<'EOF'
{"format": "pshield-scenario/1", "name": "s", "map": {"rows": ["#####", "#...#", "#####"]},
 "agents": [{"name": "a", "start": [1, 1], "goal": [3, 1]}]}
EOF
build/cli/pshield validate s.json
```

```text
output, not run: build/cli/pshield frobnicate
```

<!-- docs-test: long (a test of the marker) -->
```sh
build/cli/pshield experiment table1 --episodes 20 --seed 1 -o results
build/bench/pshield_coordination --cases paper,file:examples/exp2-symmetric.json --methods ours
```

<!-- docs-test: set E=exp2-symmetric -->
```sh
build/cli/pshield show examples/E.json
```

<!-- docs-test: needs no-such-tool-here -->
```sh
false
```

<!-- docs-test: skip cmake (a test of the marker) -->
```sh
cmake --build no-such-build-tree --target pshield
build/cli/pshield validate s.json
```
"""

MUTANTS = {
    "a command that exits 1": ("-o bad.cert  # exit 1: violated", "-o bad.cert", "exit 1, expected 0"),
    "an expected exit that does not happen":
        ("--trace t.json --quiet\n", "--trace t.json --quiet  # exit 1\n", "expected 1"),
    "a wrong option in a long block": ("--seed 1 -o results", "--seed 1 --no-such-option -o results",
                                       "does not list the option --no-such-option"),
    "a wrong option in a continuation": ("  -o t.svg", "  --colour red -o t.svg", "--colour"),
    "an unknown subcommand": ("pshield experiment table1", "pshield experiment table2", "no such subcommand"),
    "a file nobody writes": ("--trace t.json \\", "--trace u.json \\", "reads u.json"),
    "a bench case file that is not there": ("file:examples/exp2-symmetric.json", "file:examples/exp2-missing.json",
                                            "reads examples/exp2-missing.json"),
    "an untagged fence": ("```text\n", "```\n", "untagged fence"),
    "a running block that needs a long one":
        ("build/cli/pshield show examples/E.json", "build/cli/pshield experiment plot results/x.csv",
         "mark this block too"),
    "an unknown marker": ("docs-test: long (", "docs-test: lengthy (", "unknown docs-test marker"),
    "a stand-in name given no value": ("set E=exp2-symmetric", "set F=exp2-symmetric", "reads examples/E.json"),
    "a python script's wrong option":
        ("build/cli/pshield validate s.json\n```\n\n```text",
         "build/cli/pshield validate s.json\npython3 tools/pshield-check.py --frobnicate bad.cert s.json\n```\n\n```text",
         "--frobnicate"),
    "a needed tool that is there": ("needs no-such-tool-here", "needs bash", "exit 1, expected 0"),
    "a skipped program that runs": ("skip cmake (a test of the marker)", "set X=y", "exit 1, expected 0"),
    "a target that does not exist": ("--target pshield\n", "--target pshield_frobnicate\n", "defines the target"),
}


def self_test(src, build):
    """The checker passes a good page and fails every mutant of it."""
    failures = []
    work = tempfile.mkdtemp(prefix="doc-commands-self-")
    try:
        good = os.path.join(work, "good.md")
        with open(good, "w", encoding="utf-8") as f:
            f.write(GOOD)
        errs = run_page(good, src, build, False, log=lambda s: None)
        if errs:
            failures.append("the good page fails: " + "; ".join(errs))
        else:
            print("ok: the good page passes")
        for name, (old, new, expect) in MUTANTS.items():
            assert GOOD.count(old) == 1, name
            if "file:" in old and not os.path.isdir(os.path.join(build, "bench")):
                # Blocks naming a program this build tree lacks are not checked
                # (the sanitizer build has no bench); the Release suite runs it.
                print(f"not run: the mutant '{name}' (no build/bench in {build})")
                continue
            path = os.path.join(work, "mutant.md")
            with open(path, "w", encoding="utf-8") as f:
                f.write(GOOD.replace(old, new))
            errs = run_page(path, src, build, False, log=lambda s: None)
            if not errs:
                failures.append(f"the mutant '{name}' passes")
            elif not any(expect in e for e in errs):
                failures.append(f"the mutant '{name}' fails, but not saying {expect!r}: " + "; ".join(errs))
            else:
                print(f"ok: the mutant '{name}' fails: {errs[0].splitlines()[0]}")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", required=True, help="the build tree (build/cli/pshield, build/bench, ...)")
    ap.add_argument("--src", required=True, help="the source tree")
    ap.add_argument("--long", action="store_true", help="run the blocks marked long too")
    ap.add_argument("--fences", action="store_true", help="only check every page's fences and markers")
    ap.add_argument("--covered", default="", help="with --fences: the pages (comma-separated) some test runs")
    ap.add_argument("--self-test", action="store_true", help="check that the checker fails on broken pages")
    ap.add_argument("docs", nargs="*")
    a = ap.parse_args()
    src, build = os.path.abspath(a.src), os.path.abspath(a.build)
    if a.self_test:
        errors = self_test(src, build)
    elif a.fences:
        errors = check_fences(src, a.docs, set(a.covered.split(",")))
        if not errors:
            print(f"{len(a.docs)} pages: every fence is tagged")
    else:
        errors = []
        for d in a.docs:
            errors += run_page(os.path.join(src, d), src, build, a.long)
    for e in errors:
        print("FAIL: " + e)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
