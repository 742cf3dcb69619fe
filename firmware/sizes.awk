# Flash and RAM of the firmware by origin, from its GNU ld map file (-Wl,-Map):
#   awk -f firmware/sizes.awk zerog-firmware.map
# Every input section the link kept is attributed to one of: zerog (the Rust staticlib's own
# code and constants: controller, dynamics, core, libm), compiler-builtins (Rust's soft-float
# and memcpy helpers), the stored test sequence (main.o's zerog_seq_* constants), the firmware
# C code (startup, output, semihosting, main), and newlib/libgcc. Debug sections are skipped.

function origin(object, section) {
    if (object ~ /libzerog_ffi\.a\(compiler_builtins/) return "compiler-builtins"
    if (object ~ /libzerog_ffi\.a\(/) return "zerog"
    if (section ~ /zerog_seq_/) return "stored sequence"
    if (object ~ /\/(startup|output|semihosting|main|panic_probe)\.o$/) return "firmware C"
    return "newlib/libgcc"
}

function kind(section) {
    if (section ~ /^\.(text|rodata|vectors|ARM\.ex)/) return "text"
    if (section ~ /^\.data/) return "data"
    if (section ~ /^\.bss|^COMMON/) return "bss"
    return ""
}

function add(section, size, object,    k, o) {
    k = kind(section)
    if (k == "" || size == 0) return
    o = origin(object, section)
    total[o, k] += size
    seen[o] = 1
}

/^Linker script and memory map/ { on = 1; next }
!on { next }
# A section name alone on its line: its address, size and object follow on the next line.
/^ [.A-Za-z_][^ ]*$/ { pending = $1; next }
# "name address size object" on one line, or "address size object" after a pending name.
{
    # Input sections are indented; output sections (".text 0x... 0x...") start in column 0.
    if ($0 ~ /^ [.A-Z]/ && $2 ~ /^0x/ && $3 ~ /^0x/ && NF >= 4) {
        add($1, strtonum_hex($3), $4)
    } else if (pending != "" && $1 ~ /^0x/ && $2 ~ /^0x/ && NF >= 3) {
        add(pending, strtonum_hex($2), $3)
    }
    pending = ""
}

function strtonum_hex(s,    n, i, c) {
    n = 0
    s = tolower(substr(s, 3))
    for (i = 1; i <= length(s); i++) {
        c = index("0123456789abcdef", substr(s, i, 1)) - 1
        n = n * 16 + c
    }
    return n
}

END {
    printf "%-20s %8s %8s %8s\n", "origin", "text", "data", "bss"
    n = split("zerog compiler-builtins firmware-C stored-sequence newlib/libgcc", order, " ")
    for (i = 1; i <= n; i++) {
        o = order[i]
        gsub("-C", " C", o); gsub("stored-", "stored ", o)
        printf "%-20s %8d %8d %8d\n", o, total[o, "text"], total[o, "data"], total[o, "bss"]
        t += total[o, "text"]; d += total[o, "data"]; b += total[o, "bss"]
    }
    printf "%-20s %8d %8d %8d\n", "all", t, d, b
}
