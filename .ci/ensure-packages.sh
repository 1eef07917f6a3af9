#!/usr/bin/env bash
# ensure-packages.sh host|all - installs the Debian packages a make goal needs, only if some are
# missing (run by `make demo` with `host` and `make test` with `all`; idempotent and quick).
#   host  the packages of .ci/install-host.sh (build/qvr: libpng, Teem)
#   all   the packages of every .ci/install-*.sh (the whole test suite)
# Each install script prints its package list with --list, so the check and the install use the
# same list. Everything installed: exit 0 after one dpkg-query (well under a second). Something
# missing: as root, apt-get update once, then the install scripts of the set, then exit 0 if the
# packages are there; not root, one `apt-get install ...` line to run (as root) and exit 1.
# Not a Debian system (no dpkg-query): a note on stderr and exit 0 (nothing to check with).
set -euo pipefail
cd "$(dirname "$0")/.."
set_name=${1:-all}
case $set_name in
    host) scripts=(.ci/install-host.sh) ;;
    all) scripts=(.ci/install-*.sh) ;;
    *) echo "ensure-packages: unknown set '$set_name' (host or all)" >&2; exit 2 ;;
esac
if ! command -v dpkg-query >/dev/null 2>&1; then
    echo "ensure-packages: no dpkg-query (not Debian): not checking packages" >&2
    exit 0
fi

wanted=()
for s in "${scripts[@]}"; do
    [ -e "$s" ] || continue
    # shellcheck disable=SC2207 # the list is whitespace-separated package names
    wanted+=($(bash "$s" --list))
done
# unique, order kept
mapfile -t wanted < <(printf '%s\n' "${wanted[@]}" | awk 'NF && !seen[$0]++')

missing_of() { # prints the packages of "$@" that are not installed (one dpkg-query)
    dpkg-query -W -f='${Package} ${Status}\n' "$@" 2>/dev/null |
        awk 'FNR == NR { if ($NF == "installed" && $(NF-1) == "ok") { sub(/:.*/, "", $1); ok[$1] = 1 }
                         next }
             !($0 in ok)' - <(printf '%s\n' "$@")
}

mapfile -t missing < <(missing_of "${wanted[@]}")
[ ${#missing[@]} -eq 0 ] && exit 0

if [ "$(id -u)" -ne 0 ]; then
    echo "ensure-packages: missing Debian packages for make ($set_name); as root run:" >&2
    echo "apt-get update && apt-get install -y --no-install-recommends ${missing[*]}" >&2
    exit 1
fi
echo "ensure-packages: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update >&2
for s in "${scripts[@]}"; do
    [ -e "$s" ] || continue
    bash "$s" >&2
done
mapfile -t missing < <(missing_of "${wanted[@]}")
if [ ${#missing[@]} -ne 0 ]; then
    echo "ensure-packages: still missing after the install scripts: ${missing[*]}" >&2
    exit 1
fi
