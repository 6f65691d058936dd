# profile_table.awk: the table of scripts/bench.sh's profile.txt, from the text of
#   callgrind_annotate --inclusive=yes --tree=calling
# (each "  Ir (pct)  *  file:caller [object]" line is followed by one "  Ir (pct)  >   file:callee (Nx) [object]"
# line per callee: the inclusive instructions of those N calls).
#
# Variables (awk -v):
#   want       the functions of the table, in its order, separated by spaces (C++ names without their arguments)
#   per_world  those of them that serve every gyro of a world at once: their Ir_per_gyro is Ir_per_call / n
#   n          the number of gyros of the profiled run
#
# A function's figures are the sum over its callers of the calls to it and to its compiler clones (name.part.N,
# name.isra.N, name.constprop.N, name.cold, callgrind's cycle marks name'N), except the calls a function makes to
# itself or its own clone (the split-off part of a partly inlined function, a recursion): their instructions are
# already in the outer call. A wanted function with no call in the profile (renamed, made static and inlined, or
# not built) is an error: its name on stderr and exit status 1, no table.
function base_name(name) {
    sub(/^(\?\?\?|[^ ]*\.[A-Za-z]+):/, "", name) # the file, or ??? without debug information
    sub(/ \[.*$/, "", name)                    # the object
    sub(/\(.*$/, "", name)                      # C++ arguments
    sub(/'[0-9]+$/, "", name)                   # callgrind's cycle mark
    while (sub(/\.(part|isra|constprop|lto_priv)\.[0-9]+$/, "", name) || sub(/\.cold$/, "", name)) {}
    return name
}
BEGIN {
    wanted = split(want, want_list, " ")
    split(per_world, world_list, " ")
    for (i in world_list) is_world[world_list[i]] = 1
    caller = ""
}
/^ *[0-9,]+ .*  \*  / {
    line = $0
    sub(/^ *[0-9,]+ \([^)]*\)  \*  /, "", line)
    caller = base_name(line)
    next
}
/^ *[0-9,]+ .*  >   / {
    ir = $1
    gsub(",", "", ir)
    line = $0
    if (!match(line, /\([0-9,]+x\)/)) next
    calls = substr(line, RSTART + 1, RLENGTH - 3)
    gsub(",", "", calls)
    sub(/^ *[0-9,]+ \([^)]*\)  >   /, "", line)
    sub(/ \([0-9,]+x\).*$/, "", line)
    callee = base_name(line)
    if (callee == caller) next
    total_ir[callee] += ir
    total_calls[callee] += calls
}
END {
    missing = 0
    for (i = 1; i <= wanted; ++i) {
        f = want_list[i]
        if (!(f in total_calls) || total_calls[f] == 0) {
            printf "profile_table: '%s' has no call in the profile (renamed, inlined or not built? update the list)\n", f > "/dev/stderr"
            missing = 1
        }
    }
    if (missing) exit 1
    printf "%-58s %14s %14s %10s\n", "function", "Ir_per_call", "Ir_per_gyro", "calls"
    for (i = 1; i <= wanted; ++i) {
        f = want_list[i]
        per_call = total_ir[f] / total_calls[f]
        per_gyro = (f in is_world) ? sprintf("%.1f", per_call / n) : "-"
        printf "%-58s %14.1f %14s %10.0f\n", f, per_call, per_gyro, total_calls[f]
    }
}
