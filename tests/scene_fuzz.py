#!/usr/bin/env python3
"""Scene fuzzing: generated mutations of valid scenes and of --set overrides,
each through the program, must end as README.md and docs/scenes.md say:
  - exit 0 (valid), 2 (a bad scene) or, for a run, 3 (a valid scene that went
    unstable); never a crash (a signal, exit 1), a hang (the time limit) or a
    sanitizer report;
  - exit 2 prints one line that names the key (as written) or the line of
    the file (file:LINE or --set '...');
  - a run that exits 2 writes nothing: its run folder does not exist.
The mutations: wrong types, out-of-range values, NaN, inf, huge and tiny
numbers, unknown and misspelt keys and sections, duplicate keys and tables,
unicode, empty sections, truncated files, binary junk, malformed overrides.
Seeded: the same cases every time. Each case runs `coagflow check`; every
RUN_EVERY-th case also runs `coagflow run` (a few steps).

usage: scene_fuzz.py COAGFLOW WORK_DIR [--cases N] [--seed S] [--jobs J]
"""
import argparse
import collections
import concurrent.futures
import os
import random
import re
import shutil
import subprocess
import sys
import tomllib

# A small scene that runs a few steps in a fraction of a second.
BASE = """\
[scene]
n_particles = 60
volume_fraction = 0.09
seed = 3

[particles]
radius = 125e-9
surface_energy = 1e-4
surface_potential = 0.02

[walls]
lower = "adhesive"

[flow]
shear_rate = 1e6
coupling = "two-way"

[lubrication]
enabled = true

[time]
dt = 1e-10
end_tGphi = 0.001

[output]
interval_tGphi = 0.0005
snapshot_interval_tGphi = 0.0005
progress = false
"""
RUN_EVERY = 6
TIME_LIMIT_S = 30
BAD_NUMBERS = ["nan", "-nan", "inf", "+inf", "-inf", "-1.0", "-1", "0", "0.0", "-0.0", "1e308", "-1e308",
               "1e-308", "5e-324", "1e300", "1e-300", "9223372036854775807", "-9223372036854775808",
               "2147483648", "1e400", "0x7fffffff", "1_000", "1.", ".5", "1e", "--1"]
BAD_VALUES = ['"text"', '""', '"ä€😀"', "true", "false", "[1, 2]", "[]", "{ a = 1 }", "1979-05-27",
              "07:32:00", '"\\u0000"', "'literal'", '"""multi\nline"""']
JUNK = ["\x00", "\x01\x02\x03", "\xff\xfe", "\u202e", "\t\t", "\r", "[[", "]]", "=", "#", '"', "\\", "\ufeff"]


def catalogue(exe, work):
    """Every scene key and its value type, from a resolved scene.toml."""
    base = os.path.join(work, "base.toml")
    with open(base, "w") as f:
        f.write(BASE)
    out = os.path.join(work, "catalogue.run")
    done = subprocess.run([exe, "run", base, "-o", out, "--force", "--set", "time.max_steps=1"],
                          capture_output=True, text=True, env=env())
    if done.returncode != 0:
        sys.exit(f"the fuzzer's base scene does not run:\n{done.stderr}")
    with open(os.path.join(out, "scene.toml"), "rb") as f:
        resolved = tomllib.load(f)
    return {(s, k): type(v).__name__ for s, table in resolved.items() for k, v in table.items()}


def env():
    return dict(os.environ, OMP_NUM_THREADS="1", OMP_PROC_BIND="false")


def set_value(text, section, key, value):
    """The base text with section.key's line replaced by key = value (or added)."""
    lines = text.split("\n")
    current = None
    for i, line in enumerate(lines):
        m = re.match(r"\[(\w+)\]", line)
        if m:
            current = m.group(1)
        elif current == section and re.match(rf"{re.escape(key)}\s*=", line):
            lines[i] = f"{key} = {value}"
            return "\n".join(lines)
    header = f"[{section}]"
    if header in lines:
        at = lines.index(header) + 1
        lines.insert(at, f"{key} = {value}")
    else:
        lines += [header, f"{key} = {value}"]
    return "\n".join(lines)


def misspell(rng, word):
    i = rng.randrange(len(word))
    op = rng.choice(["drop", "swap", "double", "upper"])
    if op == "drop" and len(word) > 1:
        return word[:i] + word[i + 1:]
    if op == "swap" and i + 1 < len(word):
        return word[:i] + word[i + 1] + word[i] + word[i + 2:]
    if op == "double":
        return word[:i] + word[i] + word[i:]
    return word[:i] + word[i].upper() + word[i + 1:]


class Case:
    def __init__(self, kind, text=None, sets=(), names=(), syntax=False):
        self.kind = kind          # the mutation's family, for the tally
        self.text = text          # scene file bytes or str (None: the base scene)
        self.sets = list(sets)    # --set arguments
        self.names = list(names)  # words the exit-2 message may name (keys, sections)
        self.syntax = syntax      # a syntax-level mutation: the message may give the line instead


def generate(rng, keys, count):
    keylist = sorted(keys)
    sections = sorted({s for s, _ in keylist})
    cases = []
    while len(cases) < count:
        family = rng.choice(["number", "number", "number", "value", "override", "override", "override",
                             "unknown_key", "misspelt_key",
                             "unknown_section", "duplicate_key", "duplicate_table", "unicode", "empty_section",
                             "truncated", "junk", "bad_override", "choice"])
        section, key = rng.choice(keylist)
        full = f"{section}.{key}"
        if family == "number":
            v = rng.choice(BAD_NUMBERS)
            cases.append(Case(family, set_value(BASE, section, key, v), names=[full], syntax=True))
        elif family == "value":
            v = rng.choice(BAD_VALUES)
            cases.append(Case(family, set_value(BASE, section, key, v), names=[full], syntax=True))
        elif family == "choice":
            text_keys = [k for k in keylist if keys[k] == "str"]
            section, key = rng.choice(text_keys)
            v = rng.choice(['"nonsense"', '"Two-Way"', '" repulsive"', '"implicit "', '"adhesive\\n"'])
            cases.append(Case(family, set_value(BASE, section, key, v), names=[f"{section}.{key}"]))
        elif family == "override":
            v = rng.choice(BAD_NUMBERS + BAD_VALUES)
            cases.append(Case(family, sets=[f"{full}={v}"], names=[full, "--set"]))
        elif family == "bad_override":
            s = rng.choice(["", "=", "=1", "flow", "flow.", ".shear_rate=1", "flow..shear_rate=1", "a.b.c=1",
                            f"{full}", f"{full}==1", f"{full} = 1", f"{section}.{misspell(rng, key)}=1",
                            f"{misspell(rng, section)}.{key}=1", f"{full}=1=2", f"{full}=[", f"{full}=\"x"])
            cases.append(Case(family, sets=[s], names=["--set"], syntax=True))
        elif family == "unknown_key":
            name = rng.choice(["frobnicate", "speed", "radius2", "shear", "x"])
            cases.append(Case(family, set_value(BASE, section, name, "1.0"), names=[f"{section}.{name}"]))
        elif family == "misspelt_key":
            wrong = misspell(rng, key)
            if (section, wrong) in keys or wrong.lower() == key.lower():
                continue
            cases.append(Case(family, set_value(BASE, section, wrong, "1.0"), names=[f"{section}.{wrong}", full]))
        elif family == "unknown_section":
            wrong = misspell(rng, section)
            if wrong in sections:
                continue
            cases.append(Case(family, BASE + f"\n[{wrong}]\nx = 1\n", names=[wrong]))
        elif family == "duplicate_key":
            text = set_value(BASE, section, key, "1.0").replace(f"{key} = 1.0", f"{key} = 1.0\n{key} = 2.0")
            cases.append(Case(family, text, names=[full], syntax=True))
        elif family == "duplicate_table":
            cases.append(Case(family, BASE + f"\n[{section}]\n", names=[section], syntax=True))
        elif family == "unicode":
            name = rng.choice([key + "é", "ß" + key, key.replace("_", "\u00a0")])
            cases.append(Case(family, set_value(BASE, section, name, "1.0"), names=[name], syntax=True))
        elif family == "empty_section":
            text = re.sub(rf"\[{section}\]\n(?:[^\[\n][^\n]*\n|\n)*", f"[{section}]\n\n", BASE)
            cases.append(Case(family, text, syntax=True))
        elif family == "truncated":
            raw = BASE.encode()
            cases.append(Case(family, raw[: rng.randrange(len(raw))], syntax=True))
        elif family == "junk":
            raw = bytearray(BASE.encode())
            if rng.random() < 0.3:
                raw = bytearray(rng.randbytes(rng.randrange(1, 200)))
            else:
                at = rng.randrange(len(raw))
                raw[at:at] = rng.choice(JUNK).encode("utf-8", "surrogatepass")
            cases.append(Case(family, bytes(raw), syntax=True))
    return cases


def run_case(exe, work, index, case):
    """Runs a case; returns (index, case, [(command, exit code, stderr, problem or None)])."""
    folder = os.path.join(work, f"case{index:05d}")
    os.makedirs(folder, exist_ok=True)
    scene = os.path.join(folder, "scene.toml")
    data = BASE if case.text is None else case.text
    with open(scene, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)
    sets = sum((["--set", s] for s in case.sets), [])
    results = []
    commands = [["check", scene] + sets]
    if index % RUN_EVERY == 0:
        commands.append(["run", scene, "-o", os.path.join(folder, "out.run")] + sets +
                        ["--set", "time.max_steps=3"])
    for cmd in commands:
        try:
            done = subprocess.run([exe] + cmd, capture_output=True, timeout=TIME_LIMIT_S, env=env())
            code, err = done.returncode, done.stderr.decode("utf-8", "replace")
        except subprocess.TimeoutExpired:
            results.append((cmd[0], None, "", f"no answer within {TIME_LIMIT_S} s"))
            continue
        results.append((cmd[0], code, err, judge(cmd, code, err, case, folder)))
    if not any(problem for *_, problem in results):  # a failing case keeps its folder, to rerun by hand
        shutil.rmtree(folder, ignore_errors=True)
    return index, case, results


def judge(cmd, code, err, case, folder):
    allowed = {0, 2} if cmd[0] == "check" else {0, 2, 3}
    if re.search(r"Sanitizer|runtime error:", err):
        return "sanitizer report: " + err.strip().splitlines()[0]
    if code < 0:
        return f"killed by signal {-code}"
    if code not in allowed:
        return f"exit {code}: {err.strip()[:300]}"
    if code == 2:
        lines = [l for l in err.strip().splitlines() if l.startswith("coagflow: ")]
        if not lines:
            return "exit 2 without a 'coagflow: ' message"
        named = any(n in err for n in case.names)
        # A syntax-level mutation (a truncated file, junk, a bad literal) is
        # named by its line, or by the key it left inconsistent.
        located = re.search(r"\.toml:\d+", err) is not None or "--set '" in err or \
            re.search(r"key '\w+\.\w+'", err) is not None
        if not named and not (case.syntax and located):
            return f"exit 2 names none of {case.names}: {lines[0][:300]}"
        if cmd[0] == "run" and os.path.exists(os.path.join(folder, "out.run")):
            return "a run that exited 2 wrote its run folder"
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("coagflow")
    ap.add_argument("work")
    ap.add_argument("--cases", type=int, default=1200)
    ap.add_argument("--seed", type=int, default=20261218)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    keys = catalogue(a.coagflow, a.work)
    rng = random.Random(a.seed)
    cases = generate(rng, keys, a.cases)
    tally = collections.Counter()
    families = collections.Counter()
    failures = []
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        for index, case, results in pool.map(lambda ic: run_case(a.coagflow, a.work, *ic), enumerate(cases)):
            families[case.kind] += 1
            for command, code, _, problem in results:
                tally[(command, code)] += 1
                if problem:
                    failures.append(f"case {index} ({case.kind} of {case.names}, sets {case.sets}, in "
                                    f"{a.work}/case{index:05d}) {command}: {problem}")
    print(f"{len(cases)} cases (seed {a.seed}) in {len(keys)} keys; families: "
          + ", ".join(f"{k} {v}" for k, v in sorted(families.items())))
    for command in ("check", "run"):
        codes = {code: n for (c, code), n in tally.items() if c == command}
        print(f"  {command}: " + ", ".join(f"exit {code}: {n}" for code, n in sorted(codes.items(), key=str)))
    for line in failures[:40]:
        print("FAIL:", line)
    print(f"{len(failures)} cases broke the contract")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
