# Sourced by scripts/setup.sh and scripts/cgal-compare.sh (not run on its own).
#
# apt_install LABEL PKG...: installs the packages that dpkg does not list, with apt-get
# when running as root; otherwise prints the sudo line to run and returns 1.
apt_install() {
  local label=$1
  shift
  local missing=()
  local pkg
  for pkg in "$@"; do
    dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "$label: installing ${missing[*]}"
    apt-get update -q
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}"
  else
    echo "$label: missing system packages. Run:" >&2
    echo "  sudo apt-get install -y ${missing[*]}" >&2
    return 1
  fi
}
