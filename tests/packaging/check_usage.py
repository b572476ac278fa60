#!/usr/bin/env python3
"""The README's usage block (under "## Command-line tool") names every option of every command
of the built tool, and only options the tool has.

usage: check_usage.py README.md path/to/optimark

Each command's options are read from `optimark <command> --help` (CLI11's own listing, so the
check follows the code, not a copy of it); the README's are the `--option` tokens of that
command's lines in the block: the line that starts `optimark <command>` and the indented lines
after it, plus the `INPUT = ...` lines for a command that takes INPUT; every command that
`optimark --help` lists needs such a line. Why: the block is what a user reads first, and it had
fallen behind the tool by 25 options without any test failing.
"""
import re
import subprocess
import sys

OPTION = re.compile(r"--[a-z][a-z0-9-]*")


def usage_block(readme):
    text = open(readme, encoding="utf-8").read()
    section = text[text.index("## Command-line tool"):]
    body = section[section.index("```\n") + 4:]
    return body[:body.index("```")]


def readme_options(block):
    """{command: (options, takes INPUT)} from the usage block; "INPUT" holds INPUT's options."""
    sections = {}
    current = None
    for line in block.splitlines():
        start = re.match(r"optimark ([a-z]+)\b", line)
        if line.startswith("INPUT ="):
            current = "INPUT"
        elif start:
            current = start.group(1)
        elif line.startswith("optimark "):  # optimark --version
            current = None
        if current is None:
            continue
        options, takes_input = sections.get(current, (set(), False))
        sections[current] = (options | set(OPTION.findall(line)), takes_input or bool(re.search(r"\bINPUT\b", line)))
    return sections


def tool_options(tool, command):
    """The option names `optimark <command> --help` lists (aliases included), less --help."""
    out = subprocess.run([tool, command, "--help"], check=True, capture_output=True, text=True).stdout
    names = set()
    for line in out.splitlines():
        head = re.match(r"\s+(-[^\s]+)", line)  # "  -q,--quiet   text" or "  --out,--output TEXT"
        if head:
            names |= set(OPTION.findall(head.group(1)))
    return names - {"--help"}


def tool_commands(tool):
    """The subcommands `optimark --help` lists."""
    out = subprocess.run([tool, "--help"], check=True, capture_output=True, text=True).stdout
    listing = out[out.index("Subcommands:"):].splitlines()[1:]
    return {m.group(1) for m in (re.match(r"\s+([a-z]+)\s", line) for line in listing) if m}


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sections = readme_options(usage_block(sys.argv[1]))
    input_options = sections.pop("INPUT", (set(), False))[0]
    commands = tool_commands(sys.argv[2])
    problems = [f"optimark {c}: a command of the tool, with no line in the README's usage block"
                for c in sorted(commands - set(sections))]
    problems += [f"optimark {c}: in the README's usage block, not a command of the tool"
                 for c in sorted(set(sections) - commands)]
    sections = {c: v for c, v in sections.items() if c in commands}
    for command, (options, takes_input) in sorted(sections.items()):
        documented = options | (input_options if takes_input else set())
        actual = tool_options(sys.argv[2], command)
        for name in sorted(actual - documented):
            problems.append(f"optimark {command}: {name} is an option of the tool, missing from the README's usage block")
        for name in sorted(documented - actual):
            problems.append(f"optimark {command}: {name} is in the README's usage block, not an option of the tool")
    for p in problems:
        print(p)
    if problems:
        sys.exit(1)
    print(f"usage block: {len(sections)} commands, every option listed")


if __name__ == "__main__":
    main()
