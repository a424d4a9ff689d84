#!/usr/bin/env bash
# Installs every build, test and run dependency of libvehaero on Debian bookworm (run as root).
# Idempotent: quiet and quick when everything is already there.
#   --with-openfoam  also Debian's OpenFOAM (v1912: checkMesh, pimpleFoam), for the side-by-side checks
#   VEHAERO_FUZZ=ON  also the fuzzing tools (clang-14, libFuzzer), for scripts/run-fuzz.sh
set -euo pipefail
optional_pkgs=()
for arg in "$@"; do
  case "$arg" in
    --with-openfoam) optional_pkgs+=(openfoam) ;;
    *) echo "setup.sh: unknown option '$arg' (known: --with-openfoam)" >&2; exit 2 ;;
  esac
done

pkgs=(
  build-essential cmake ninja-build pkg-config git clang-format
  libeigen3-dev libtrilinos-kokkos-dev petsc-dev libscotch-dev libptscotch-dev libcgns-dev cgns-convert
  libfmt-dev libtomlplusplus-dev libcli11-dev libboost-dev
  openmpi-bin libopenmpi-dev
  python3-matplotlib python3-numpy
  "${optional_pkgs[@]}"
)
backports_pkgs=(libcatch2-dev)
# VEHAERO_FUZZ=ON: also clang and the libFuzzer runtime, for scripts/run-fuzz.sh.
if [ "${VEHAERO_FUZZ:-OFF}" = ON ]; then
  pkgs+=(clang-14 libclang-rt-14-dev libfuzzer-14-dev)
fi

missing=()
for p in "${pkgs[@]}" "${backports_pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

if [ "$(id -u)" -ne 0 ]; then
  echo "setup.sh: missing packages (${missing[*]}); run as root to install them" >&2
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive
# Catch2 v3 is only in bookworm-backports.
bp=/etc/apt/sources.list.d/bookworm-backports.sources
if [ ! -f "$bp" ] && ! grep -rqs "bookworm-backports" /etc/apt/sources.list /etc/apt/sources.list.d/; then
  cat >"$bp" <<'SRC'
Types: deb
URIs: http://deb.debian.org/debian
Suites: bookworm-backports
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
fi
echo "setup.sh: installing ${missing[*]}"
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${pkgs[@]}" >/dev/null
apt-get install -y -qq --no-install-recommends -t bookworm-backports "${backports_pkgs[@]}" >/dev/null
echo "setup.sh: done"
