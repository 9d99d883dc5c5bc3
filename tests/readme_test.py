#!/usr/bin/env python3
"""Runs every shell command of README.md against a build, in a temporary directory, and
checks its exit code; the Prolog sessions that follow a `swipl` command are run too.

    tests/readme_test.py SOURCE_DIR BUILD_DIR SHARED_DATA

What runs: the fenced ```sh blocks, in order, each command in the same temporary
directory (so a store made by one block is there for the next). Left aside, as the issue
that asked for this test says: `make` targets (they install and build, which ctest has
done) and ROS blocks (fenced ```ros-sh: they start long-running processes; `make test-ros` starts the node through the same launch file). Paths in the README are
written as a user in a checkout types them (`build/placekb`, `../shared/data`,
`examples/...`, `prolog`); the temporary directory gets links with those names.

A command is expected to exit 0, unless its line ends in a comment `# exits N`. A comment
ending in `says "TEXT"` (`# says "TEXT"`, `# exits N; says "TEXT"`) also wants TEXT in
what the command prints (stdout and stderr): the README's statements about refusals and
reports are checked, not only their exit codes.
A ```prolog block after a command that starts an interactive `swipl` is that session:
its `?- Goal.` queries run in one swipl process started the same way; each must succeed or
fail, never raise an error (a query whose expected answer in the README is `false.` may
fail). Exit 0 when everything passed, 1 otherwise; 77 (skipped) when SHARED_DATA is absent.
Under ASan, $PLACEKB_SWIPL names a wrapper that preloads the sanitizer runtimes; it
replaces the README's `swipl`.
"""
import os, re, shlex, subprocess, sys, tempfile

src, build, shared = (os.path.abspath(p) for p in sys.argv[1:4])
if not os.path.isdir(shared):
    print(f"SKIPPED: {shared} is absent (the README's commands read the shared data)")
    sys.exit(77)

with open(os.path.join(src, "README.md")) as f:
    readme = f.read()

# (language, first line number, text) of every fenced block.
blocks = [(m.group(1), readme.count("\n", 0, m.start()) + 2, m.group(2))
          for m in re.finditer(r"^```([\w-]*)\n(.*?)^```", readme, re.S | re.M)]


def commands(text):
    """The commands of a shell block: continuation lines joined, comments dropped,
    with the `# exits N` annotation returned as the expected code."""
    out, cur = [], ""
    for line in text.splitlines():
        if line.rstrip().endswith("\\"):
            cur += line.rstrip()[:-1] + " "
            continue
        cur += line
        expected, says = 0, None
        m = re.search(r"#\s*exits\s+(\d+)\s*(;|$)", cur)
        if m:
            expected = int(m.group(1))
        m = re.search(r"#.*\bsays\s+\"([^\"]*)\"\s*$", cur)
        if m:
            says = m.group(1)
        try:
            words = shlex.split(cur, comments=True)
        except ValueError:
            words = None
        if words:
            out.append((cur.strip(), expected, says))
        cur = ""
    return out


def queries(text):
    """The `?- Goal.` queries of a Prolog session block (answers in between left out)."""
    out, cur = [], None
    for line in text.splitlines():
        code = re.sub(r"%.*$", "", line).rstrip()
        if cur is None:
            if code.startswith("?-"):
                cur = code[2:].strip()
            else:
                continue
        else:
            cur += " " + code.strip()
        if cur.endswith("."):
            out.append(cur[:-1])
            cur = None
    return out


tmp = tempfile.mkdtemp(prefix="placekb_readme_")
for name, target in [("build", build), ("prolog", os.path.join(src, "prolog")),
                     ("examples", os.path.join(src, "examples")),
                     ("docs", os.path.join(src, "docs"))]:
    os.symlink(target, os.path.join(tmp, name))
env = dict(os.environ)
env["PATH"] = build + os.pathsep + env.get("PATH", "")
env.pop("PLACEKB_DB", None)

swipl = os.environ.get("PLACEKB_SWIPL", "swipl")
failures, ran = [], 0
swipl_cmd = None
for lang, lineno, text in blocks:
    if lang == "prolog" and swipl_cmd:
        goals = queries(text)
        # Each query as text, read back with the session's operators and variable names.
        quoted = ", ".join('"' + g.replace("\\", "\\\\").replace('"', '\\"') + '"' for g in goals)
        script = (":- initialization(main, main).\n"
                  f"main :- forall(member(Text, [{quoted}]), run(Text)).\n"
                  "run(Text) :- term_string(G, Text),\n"
                  "    catch((call(G) -> R = true ; R = false), E, R = error(E)),\n"
                  "    format(\"~q: ~s~n\", [R, Text]), ( R = error(_) -> halt(1) ; true ).\n")
        path = os.path.join(tmp, f"session_{lineno}.pl")
        with open(path, "w") as f:
            f.write(script)
        argv = [swipl] + shlex.split(swipl_cmd)[1:] + [path]
        p = subprocess.run(argv, cwd=tmp, env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
        ran += len(goals)
        print(f"README.md:{lineno}: swipl session, {len(goals)} queries: exit {p.returncode}")
        if p.returncode != 0:
            failures.append((lineno, "swipl session", p.stdout[-3000:]))
        swipl_cmd = None
        continue
    if lang != "sh":
        continue
    for cmd, expected, says in commands(text):
        if re.match(r"^make\b", cmd):
            continue
        words = shlex.split(cmd, comments=True)
        if words[0] == "swipl" and not any(w in ("-g", "-t") for w in words) and \
                not any(w.endswith(".pl") for w in words):
            swipl_cmd = " ".join(shlex.quote(w) for w in words)  # the next prolog block
            continue
        shell = cmd.replace("../shared/data", shared)
        if words[0] == "swipl":
            shell = shlex.quote(swipl) + shell[len("swipl"):]
        p = subprocess.run(["bash", "-c", shell], cwd=tmp, env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, stdin=subprocess.DEVNULL)
        ran += 1
        ok = p.returncode == expected and (says is None or says in p.stdout)
        want = f"want {expected}" + (f", says {says!r}" if says is not None else "")
        print(f"README.md:{lineno}: {'ok  ' if ok else 'FAIL'} exit {p.returncode} ({want}): {cmd}")
        if not ok:
            failures.append((lineno, cmd, p.stdout[-3000:]))

for lineno, cmd, out in failures:
    print(f"\n---- README.md:{lineno}: {cmd}\n{out}")
print(f"\n{ran} README commands and queries run, {len(failures)} failed")
subprocess.run(["rm", "-rf", tmp])
sys.exit(1 if failures or ran == 0 else 0)
