# Sourced by the bench/*_figures.sh scripts for the options they share:
#   figures_args SCRIPT USAGE_LINES DEFAULT_OUT "$@"
# sets bin (--bin, default build/bin), quick (1 with --quick, else 0) and out (--out, default
# DEFAULT_OUT), made empty and absolute; any other argument prints the script's usage lines
# (a sed range such as 2,9) and exits 2. Needs root set to the repository.
figures_args() {
  local script=$1 usage=$2
  out=$3 bin=$root/build/bin quick=0
  shift 3
  while [ $# -gt 0 ]; do
    case "$1" in
      --quick) quick=1; shift ;;
      --bin) bin=$(realpath "$2"); shift 2 ;;
      --out) out=$2; shift 2 ;;
      *) sed -n "${usage}p" "$script" >&2; exit 2 ;;
    esac
  done
  rm -rf "$out"; mkdir -p "$out"; out=$(realpath "$out")
}
