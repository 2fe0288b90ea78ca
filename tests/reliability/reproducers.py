#!/usr/bin/env python3
"""The reproducers of issue 14, run against a `coco` binary: one Markdown table row per case with its exit
code, its first diagnostic, the wall-clock seconds and the peak resident memory (from `/usr/bin/time -v`).

Usage: tests/reliability/reproducers.py [PATH/TO/coco]   (default: target/release/coco)

Every input is generated here, in a temporary folder (nothing large is committed). Each run gets 180 s
and a 16 GiB address-space limit (far above what the budgets allow, so the defaults are what is
measured, and far below what would hurt the machine). The `expected` column is the documented exit code;
a row whose exit differs, that takes more than 10 s or more than 2 GB says so in its last column.
The tests that keep these cases are tests/reliability.rs (the data harness, under a memory limit in CI)
and runtime/cli/tests/reliability.rs (every subcommand, at 10^5 and 10^6 levels).
"""

import json
import os
import random
import re
import resource
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
COCO = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.path.join(ROOT, "target/release/coco")
SQUARES = os.path.join(ROOT, "tests/starmap/squares.geojson")
PURPLE = os.path.join(ROOT, "tests/starmap/purple.coco")
WORK = tempfile.mkdtemp(prefix="coco-reproducers-")
LIMIT_SECONDS = 180
ANSWERED_7 = '"id":7'
ROWS = []


def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (16 << 30, 16 << 30))


def write(name, text, mode="w"):
    path = os.path.join(WORK, name)
    with open(path, mode) as out:
        out.write(text)
    return path


def first_diagnostic(stderr, stdout):
    for pattern in (r"error\[E\d{4}\][^\n]*", r"warning\[W\d{4}\][^\n]*", r"error: [^\n]*"):
        for text in (stderr, stdout):
            match = re.search(pattern, text)
            if match:
                return match.group(0)[:90]
    for text in (stderr, stdout):
        for line in text.splitlines():
            if line.strip():
                return line.strip()[:90]
    return ""


def parse_time(report):
    seconds = rss = None
    for line in report.splitlines():
        line = line.strip()
        if line.startswith("Elapsed (wall clock) time"):
            clock = line.rsplit(" ", 1)[-1].split(":")
            seconds = sum(float(part) * 60 ** idx for idx, part in enumerate(reversed(clock)))
        if line.startswith("Maximum resident set size"):
            rss = int(line.rsplit(" ", 1)[-1]) / 1024
    return seconds, rss


def children_of(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as listing:
            return [int(child) for child in listing.read().split()]
    except OSError:
        return []


def run(item, name, args, expected, stdin=b"", send_signal=None, note=""):
    """Runs `coco ARGS` under /usr/bin/time -v; `send_signal` is (signal, seconds after start)."""
    time_report = os.path.join(WORK, "time.txt")
    command = ["/usr/bin/time", "-v", "-o", time_report, COCO, *args]
    started = time.monotonic()
    process = subprocess.Popen(
        command,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=WORK,
        preexec_fn=limit_memory,
    )
    if send_signal is not None:
        signum, delay = send_signal
        time.sleep(delay)
        for child in children_of(process.pid):
            os.kill(child, signum)
    try:
        stdout, stderr = process.communicate(stdin, timeout=LIMIT_SECONDS)
    except subprocess.TimeoutExpired:
        for child in children_of(process.pid):
            os.kill(child, signal.SIGKILL)
        stdout, stderr = process.communicate()
    elapsed = time.monotonic() - started
    stdout = stdout.decode("utf-8", "replace")
    stderr = stderr.decode("utf-8", "replace")
    seconds, rss = elapsed, None
    try:
        with open(time_report) as report:
            text = report.read()
        parsed_seconds, rss = parse_time(text)
        seconds = parsed_seconds or elapsed
        signalled = re.search(r"Command terminated by signal (\d+)", text)
        status = re.search(r"Exit status: (\d+)", text)
        code = f"signal {signalled.group(1)}" if signalled else (status.group(1) if status else "?")
    except OSError:
        code = "?"
    # /usr/bin/time reports the exit of a child killed by a signal it handled as 128 + n.
    problems = []
    if str(expected) != code:
        problems.append(f"expected exit {expected}")
    if seconds > 10:
        problems.append("over 10 s")
    if rss is not None and rss > 2048:
        problems.append("over 2 GB")
    diagnostic = first_diagnostic(stderr, stdout).replace("|", "\\|")
    ROWS.append((item, name, code, diagnostic, seconds, rss, "; ".join(problems + ([note] if note else []))))
    print(f"{item:>3} {name}: exit {code}, {seconds:.2f} s, {rss or 0:.0f} MB {diagnostic}", file=sys.stderr)
    return stdout, stderr


def nested(open_text, leaf, close_text, depth):
    return open_text * depth + leaf + close_text * depth


def depth_shapes(depth):
    conjunction = "(" + ",(".join(f"b{i % 10}" for i in range(depth)) + ")" * depth
    return {
        "not": f"a :- {nested('not(', 'b', ')', depth)}.\nb.\nquery(a).\n",
        "f(f(..))": f"a :- p({nested('f(', 'x', ')', depth)}).\np(_).\nquery(a).\n",
        "[[..]]": f"a :- p({nested('[', '', ']', depth)}).\np(_).\nquery(a).\n",
        "(a,(b,..))": "".join(f"b{i}.\n" for i in range(10)) + f"a :- {conjunction}.\nquery(a).\n",
        "X = f(f(..))": f"a :- X = {nested('f(', 'x', ')', depth)}, p(X).\np(_).\nquery(a).\n",
        "1+1+..+1": f"a :- X is {'+'.join(['1'] * depth)}, X > 0.\nquery(a).\n",
    }


def lsp_frames(*messages):
    out = b""
    for message in messages:
        body = json.dumps(message).encode()
        out += b"Content-Length: %d\r\n\r\n" % len(body) + body
    return out


def lsp_session(text):
    uri = "file://" + os.path.join(WORK, "doc.coco")
    return lsp_frames(
        {"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": {"capabilities": {}}},
        {"jsonrpc": "2.0", "method": "initialized", "params": {}},
        {
            "jsonrpc": "2.0",
            "method": "textDocument/didOpen",
            "params": {"textDocument": {"uri": uri, "languageId": "coco", "version": 1, "text": text}},
        },
        {
            "jsonrpc": "2.0",
            "id": 2,
            "method": "textDocument/hover",
            "params": {"textDocument": {"uri": uri}, "position": {"line": 0, "character": 2}},
        },
        {"jsonrpc": "2.0", "id": 3, "method": "shutdown", "params": None},
        {"jsonrpc": "2.0", "method": "exit", "params": None},
    )


def lsp_answer(stdout, name):
    """The LSP rows: the published diagnostic codes and whether the hover after them was answered."""
    codes = sorted(set(re.findall(r'"code":"([EW]\d{4})"', stdout)))
    hover = '"id":2' in stdout
    ROWS[-1] = ROWS[-1][:3] + (f"published {codes}, hover {'answered' if hover else 'MISSING'}",) + ROWS[-1][4:]


def main():
    if not os.path.exists(COCO):
        sys.exit(f"no binary at {COCO}: build it with `cargo build --release -p coco-cli`")
    # 1. Depth: every shape at 10^5 and 10^6 levels in each subcommand that reads a program, the LSP, the REPL.
    for depth in (100_000, 1_000_000):
        for shape, text in depth_shapes(depth).items():
            path = write("deep.pl", text)
            label = f"{shape} x {depth:.0e}".replace("+0", "")
            for sub in (["check"], ["query"], ["emit", "--stage", "ground"], ["compile", "-o", "deep.circuit"],
                        ["mpe"], ["sample", "-N", "2"], ["explain"]):
                # A long conjunction is a long body, not nesting: it is answered (a is true).
                run(1, f"{label}: {sub[0]}", [sub[0], path, *sub[1:]], 0 if shape == "(a,(b,..))" else 1)
            run(1, f"{label}: eval", ["eval", path, "--map", SQUARES, "--grid", "4x4", "-o", "deep.csv"], 1)
            out, _ = run(1, f"{label}: lsp", ["lsp"], 0, stdin=lsp_session(text))
            lsp_answer(out, label)
            run(1, f"{label}: repl", ["repl"], 0, stdin=(text.replace("\n", " ").split("query(")[0] + "\na\n").encode())
    # 2. Grounding without bound.
    grounding = {
        "p(X) :- p(s(X))": "p(X) :- p(s(X)).\nquery(p(a)).\n",
        "nat(s(X)) :- nat(X)": "nat(0).\nnat(s(X)) :- nat(X).\nquery(nat(X)).\n",
        "l([a|T]) :- l(T)": "l([]).\nl([a|T]) :- l(T).\nquery(l(X)).\n",
        "count(N) :- count(M), N is M+1": "count(0).\ncount(N) :- count(M), N is M+1.\nquery(count(X)).\n",
        "three nested between(1,1000,_)": "a :- between(1,1000,X), between(1,1000,Y), between(1,1000,Z).\nquery(a).\n",
    }
    for name, text in grounding.items():
        # The nested between is answered since partial solutions are projected (nothing of X, Y, Z is kept).
        run(2, name, ["query", write("ground.pl", text)], 0 if "between" in name else 1)
        run(2, name + " (repl)", ["repl"], 0, stdin=(text.replace("\n", " ").split("query(")[0] + "\n" + re.search(r"query\((.*)\)\.", text).group(1) + "\n").encode())
    # 3. Knowledge compilation: 40 probabilistic edges on 10 nodes, all pairs.
    edges = "".join(f"0.5::edge(n{a},n{(a + s) % 10}).\n" for a in range(10) for s in (1, 2, 3, 7))
    path_program = edges + "path(X,Y) :- edge(X,Y).\npath(X,Y) :- edge(X,Z), path(Z,Y).\nquery(path(X,Y)).\n"
    run(3, "40 edges, query(path(X,Y))", ["query", write("path.pl", path_program)], 0, note="scale helper (issue 17)")
    run(3, "40 edges, one pair path(n0,n5)", ["query", write("path.pl", path_program), "--query", "path(n0,n5)"], 0)
    # 4. Probability-0 evidence, contradictory flags.
    run(4, "eval, evidence ok(z)=false", ["eval", PURPLE, "--map", SQUARES, "--grid", "4x4", "--evidence", "ok(z)=false", "-o", "zero.csv"], 1)
    zero = write("zero.pl", "0.5::a.\nb :- a.\nquery(b).\nevidence(a, true).\nevidence(b, false).\n")
    run(4, "compile, impossible evidence", ["compile", zero, "-o", "zero.circuit"], 1)
    run(4, "query, impossible evidence", ["query", zero], 1)
    run(4, "--evidence a=true --evidence a=false", ["query", write("ab.pl", "0.5::a.\nquery(a).\n"), "--evidence", "a=true", "--evidence", "a=false"], 1)
    # 5. Interrupted writes: no temporary file left.
    for signum, code in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        for folder in os.listdir(WORK):
            if folder.startswith(".big"):
                os.remove(os.path.join(WORK, folder))
        run(5, f"eval 3000x3000 csv, {signal.Signals(signum).name} at 1.5 s", ["eval", PURPLE, "--map", SQUARES, "--grid", "3000x3000", "--force", "-o", "big.csv"], code, send_signal=(signum, 1.5))
        left = [name for name in os.listdir(WORK) if name.startswith(".big") or name.endswith(".tmp")]
        ROWS[-1] = ROWS[-1][:3] + (f"temporary files left: {left or 'none'}",) + ROWS[-1][4:]
        run(5, f"starmap 2000x2000, {signal.Signals(signum).name} at 1.5 s", ["starmap", SQUARES, "--grid", "2000x2000", "--samples", "50", "-o", "big.star"], code, send_signal=(signum, 1.5))
        left = [name for name in os.listdir(WORK) if name.startswith(".big") or name.endswith(".tmp")]
        ROWS[-1] = ROWS[-1][:3] + (f"temporary files left: {left or 'none'}",) + ROWS[-1][4:]
    # 6. Diagnostic floods.
    run(6, "10,000-character bad atom", ["check", write("stray.pl", "a :- " + "#" * 10_000 + ".\n")], 1)
    run(6, "3,000 warnings on one 35 KB line", ["check", write("warn.pl", "".join(f"p{i}(X) :- q(Y). " for i in range(3000)) + "\nq(a).\n")], 1)
    megabyte = "a :- " + ", ".join(f"b{i}" for i in range(120_000)) + "."
    one_line = write("line.pl", megabyte + "\nquery(a).\n")
    for sub in (["check"], ["query"], ["emit", "--stage", "ground"], ["compile", "-o", "line.circuit"]):
        run(6, f"1 MB line (unknown goals): {sub[0]}", [*sub, one_line], 1)
    out, _ = run(6, "1 MB one-line document: lsp", ["lsp"], 0, stdin=lsp_session(megabyte))
    lsp_answer(out, "1 MB")
    # 7. StaR Map sizes.
    run(7, "starmap --grid 20x10 --samples 9000000", ["starmap", SQUARES, "--grid", "20x10", "--samples", "9000000", "-o", "s.star"], 2)
    run(7, "eval 5000x5000 grid", ["eval", PURPLE, "--map", SQUARES, "--grid", "5000x5000", "--force", "-o", "g.npy"], 0)
    # 8. LSP framing.
    good = lsp_frames({"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": {"capabilities": {}}})
    after = lsp_frames({"jsonrpc": "2.0", "id": 7, "method": "shutdown", "params": None}, {"jsonrpc": "2.0", "method": "exit"})
    out, _ = run(8, "Content-Length: abc, then shutdown", ["lsp"], 0, stdin=good + b"Content-Length: abc\r\n\r\n{}" + after)
    ROWS[-1] = ROWS[-1][:3] + (f"shutdown answered after the bad frame: {ANSWERED_7 in out}",) + ROWS[-1][4:]
    out, _ = run(8, "Content-Length: 10^12, short body, then shutdown", ["lsp"], 0, stdin=good + b"Content-Length: 1000000000000\r\n\r\n{}" + after)
    ROWS[-1] = ROWS[-1][:3] + (f"shutdown answered after the huge frame: {ANSWERED_7 in out}",) + ROWS[-1][4:]
    # 9. REPL Ctrl-C: runtime/cli/tests/pty.rs (a terminal is needed); not run here.
    # 10. .star validation.
    star = os.path.join(WORK, "small.star")
    run(10, "starmap 8x2 (the file the next rows damage)", ["starmap", SQUARES, "--program", PURPLE, "--grid", "8x2", "--samples", "3", "-o", star], 0)
    data = open(star, "rb").read()
    magic, header, body = data.split(b"\n", 2)
    header_json = json.loads(header)

    def damaged(name, new_header, new_body, new_magic=magic):
        path = write(name, new_magic + b"\n" + json.dumps(new_header).encode() + b"\n" + new_body, "wb")
        return ["eval", PURPLE, "--map", path, "-o", name + ".csv"]

    import struct
    nan_body = struct.pack("<d", float("nan")) + body[8:]
    old = {key: value for key, value in header_json.items() if key in ("grid", "n_samples", "seed", "layers")}
    run(10, "NaN cell (checksummed file)", damaged("nan.star", header_json, nan_body), 1)
    run(10, "NaN cell (version 1, no checksum)", damaged("nan1.star", old, nan_body, b"coco-starmap 1"), 1)
    run(10, "over = 1.5 (version 1)", damaged("range1.star", old, struct.pack("<d", 1.5) + body[8:], b"coco-starmap 1"), 1)
    reordered = dict(header_json, layers=list(reversed(header_json["layers"])))
    run(10, "layers reordered in the header", damaged("order.star", reordered, body), 1)
    accepted = 0
    rng = random.Random(14)
    flips = 1000
    started = time.monotonic()
    for _ in range(flips):
        flipped = bytearray(data)
        bit = rng.randrange(len(flipped) * 8)
        flipped[bit // 8] ^= 1 << (bit % 8)
        path = write("flip.star", bytes(flipped), "wb")
        status = subprocess.run([COCO, "eval", PURPLE, "--map", path, "-o", "flip.csv", "--quiet"], cwd=WORK, capture_output=True, preexec_fn=limit_memory)
        accepted += status.returncode == 0
    ROWS.append((10, f"{flips} random bit flips", "-", f"{accepted} accepted", time.monotonic() - started, None, ""))
    # 11. Messages.
    for name, text in (("NUL", "a :- \x00b.\n"), ("BOM inside", "a :- \ufeffb.\n"), ("U+200B", "a :- \u200bb.\n"),
                       ("NBSP", "a :-\u00a0b.\n"), ("U+202E", "a :- \u202eb.\n")):
        run(11, f"unexpected {name}", ["check", write("char.pl", text)], 1)
    run(11, "UTF-8 BOM at 1:1", ["query", write("bom.pl", "\ufeff0.5::a.\nquery(a).\n")], 0)
    run(11, "CR-only line endings with % comment", ["query", write("cr.pl", "% comment\r0.5::a.\rquery(a).\r")], 0)
    run(11, "--grid=18446744073709551615x2", ["eval", PURPLE, "--map", SQUARES, "--grid=18446744073709551615x2", "-o", "x.csv"], 2)
    # 9...9 (300 digits) is 1e300, a finite extent: accepted (a bad one's message prints `1e308`, not 300 digits).
    run(11, "overflowing --bbox", ["eval", PURPLE, "--map", SQUARES, "--bbox", "0,0," + "9" * 300 + ",1", "-o", "x.csv"], 0)
    run(11, "unknown map format", ["eval", PURPLE, "--map", write("map.xyz", "x"), "-o", "x.csv"], 2)
    run(11, "eval refusing Monte Carlo", ["eval", write("mc.pl", "x ~ normal(0,1).\ny ~ normal(0,1).\nconstitution(X, z) :- over(X, red), x > y * y.\n"), "--map", SQUARES, "--grid", "4x4", "-o", "mc.csv"], 1)
    for text, name in (("a :- X = '\\x41\\', p(X).\np(_).\nquery(a).\n", "'\\x41\\'"), ("a :- X = '\\q', p(X).\np(_).\nquery(a).\n", "'\\q'"),
                       ("a :- X = '\\u00e9', p(X).\np(_).\nquery(a).\n", "'\\u00e9'")):
        run(11, f"escape {name}", ["query", write("esc.pl", text)], 1 if "q" in name else 0)
    for expression in ("truncate(1e300)", "2**1000000", "acos(2)"):
        run(11, f"X is {expression}", ["query", write("arith.pl", f"a :- X is {expression}, X > 0.\nquery(a).\n")], 1)
    goals = 40_000
    run(11, f"{goals:,} goals in one body", ["query", write("body.pl", "".join(f"0.5::b{i}.\n" for i in range(goals)) + "a :- " + ", ".join(f"b{i}" for i in range(goals)) + ".\nquery(a).\n")], 0)

    print("| item | case | exit | first diagnostic / result | s | peak RSS MB | remark |")
    print("|---|---|---|---|---|---|---|")
    for item, name, code, diagnostic, seconds, rss, remark in ROWS:
        rss_text = f"{rss:.0f}" if rss is not None else "-"
        print(f"| {item} | {name} | {code} | {diagnostic} | {seconds:.2f} | {rss_text} | {remark} |")


if __name__ == "__main__":
    main()
