"""What the bench reads from the firmware ELF with binutils: symbols, function names at addresses, static RAM."""
import re
import subprocess


def symbols(elf):
    out = subprocess.run(["avr-nm", "-C", "--defined-only", str(elf)], capture_output=True, text=True).stdout
    table = {}
    for line in out.splitlines():
        parts = line.split(" ", 2)
        if len(parts) == 3:
            table[parts[2]] = (int(parts[0], 16), parts[1])
    return table


def bare_name(demangled):
    """A demangled function name without its clones and its argument list."""
    name = re.sub(r"( \[clone [^\]]*\])+$", "", demangled.strip())
    name = re.sub(r" const$", "", name)
    if name.endswith(")"):
        depth = 0
        for i in range(len(name) - 1, -1, -1):
            depth += {")": 1, "(": -1}.get(name[i], 0)
            if depth == 0:
                return name[:i].replace("(anonymous namespace)::", "")
    return name.replace("(anonymous namespace)::", "")


def function_at(elf, addrs):
    """The function (demangled, without its arguments) holding each flash byte address."""
    out = subprocess.run(["avr-nm", "-n", "-C", "-S", "--defined-only", str(elf)], capture_output=True,
                         text=True).stdout
    funcs = []
    for line in out.splitlines():
        parts = line.split(" ", 3)
        if len(parts) == 4 and parts[2] in "tTwW":
            funcs.append((int(parts[0], 16), int(parts[1], 16), bare_name(parts[3])))
    names = []
    for a in addrs:
        hit = [n for start, size, n in funcs if start <= a < start + size]
        names.append(hit[0] if hit else f"0x{a:x}")
    return names


def static_ram(elf):
    out = subprocess.run(["avr-size", "-A", str(elf)], capture_output=True, text=True).stdout
    sizes = {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\.\w+)\s+(\d+)", out, re.M)}
    return sizes.get(".data", 0) + sizes.get(".bss", 0) + sizes.get(".noinit", 0)
