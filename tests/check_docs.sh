#!/usr/bin/env bash
# The repository stands on its own, and its documentation's links hold:
#   check_docs.sh ROOT outside   no tracked file (except .ci/) refers to a file outside the repository
#                                (the model notes or the paper's directory beside a checkout)
#   check_docs.sh ROOT links     every relative link in README.md and docs/*.md names an existing file,
#                                and its #anchor an existing heading of that file; every docs/*.md
#                                page is linked from README.md
#   check_docs.sh ROOT numbers   README.md and docs/*.md speak to a designer: no issue, session or
#                                #NN numbers
# Each mode first runs its check on a planted fixture and requires it to find exactly the planted
# faults, so that it cannot pass by checking nothing; then it checks ROOT and prints what it counted.
set -euo pipefail
root=${1:?usage: check_docs.sh ROOT outside|links|numbers}
mode=${2:?usage: check_docs.sh ROOT outside|links|numbers}

# Assembled here so that this file does not match itself.
outside_pattern='MODEL''-NOTES|\.\./shar''ed|shar''ed/paper'
numbers_pattern='([Ii]ssue|[Ss]ession) #?[0-9]+|(^|[[:space:]])#[0-9]+\b'

# The files to scan: git's tracked files when ROOT is a checkout, else every file but build trees.
list_files() {
  local dir=$1
  if git -C "$dir" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    git -C "$dir" ls-files
  else
    (cd "$dir" && find . -type f -not -path './.git/*' -not -path './build*' -not -path './out/*' | sed 's|^\./||')
  fi
}

# Prints "file:line: text" for every reference outside the repository; the counts "files hits" on fd 3.
scan_outside() {
  local dir=$1 files=() f out
  while IFS= read -r f; do
    case "$f" in .ci/*) continue ;; esac
    [ -f "$dir/$f" ] && files+=("$f")
  done < <(list_files "$dir")
  # -I: binary files (figures) are skipped; grep exits 1 when nothing matches.
  out=$(cd "$dir" && printf '%s\0' "${files[@]}" | xargs -0 grep -I -n -E "$outside_pattern" -- || true)
  [ -n "$out" ] && echo "$out"
  echo "${#files[@]} $(grep -c . <<<"$out" || true)" >&3
}

# GitHub's heading anchor: lower case, punctuation dropped (hyphens and underscores kept), spaces to hyphens.
slug() { tr '[:upper:]' '[:lower:]' <<<"$1" | sed -E 's/[^a-z0-9 _-]//g; s/ /-/g'; }

anchors_of() {  # the anchors of a Markdown file's headings, one a line (code blocks skipped)
  local in_code=0 line
  while IFS= read -r line; do
    if [[ $line == '```'* ]]; then in_code=$((1 - in_code)); continue; fi
    ((in_code)) && continue
    if [[ $line =~ ^#+[[:space:]]+(.*)$ ]]; then slug "${BASH_REMATCH[1]}"; fi
  done <"$1"
}

# Checks every [text](target) of the given Markdown files (outside code blocks); prints each broken
# link; the counts "links anchors broken" on fd 3.
scan_links() {
  local dir=$1; shift
  local links=0 anchored=0 broken=0 md line target path anchor in_code
  for md in "$@"; do
    in_code=0
    while IFS= read -r line; do
      if [[ $line == '```'* ]]; then in_code=$((1 - in_code)); continue; fi
      ((in_code)) && continue
      while [[ $line =~ \]\(([^\)[:space:]]+)\) ]]; do
        target=${BASH_REMATCH[1]}
        line=${line#*"${BASH_REMATCH[0]}"}
        case "$target" in http://* | https://* | mailto:*) continue ;; esac
        links=$((links + 1))
        path=${target%%#*}
        anchor=""
        [[ $target == *'#'* ]] && anchor=${target#*#}
        if [ -z "$path" ]; then
          path=$md
        else
          path=$(dirname "$md")/$path
        fi
        if [ ! -e "$dir/$path" ]; then
          echo "$md: link to $target: $path does not exist"
          broken=$((broken + 1))
          continue
        fi
        if [ -n "$anchor" ]; then
          anchored=$((anchored + 1))
          # Each file's anchors once, in a cache beside the fixture.
          local cache="$fixture/anchors.$(tr '/.' '__' <<<"$dir/$path")"
          [ -f "$cache" ] || anchors_of "$dir/$path" >"$cache"
          if ! grep -qxF "$anchor" "$cache"; then
            echo "$md: link to $target: no heading with anchor #$anchor in $path"
            broken=$((broken + 1))
          fi
        fi
      done
    done <"$dir/$md"
  done
  echo "$links $anchored $broken" >&3
}

scan_numbers() {
  local dir=$1; shift
  local hits=0 md out line
  for md in "$@"; do
    if out=$(grep -n -E "$numbers_pattern" "$dir/$md"); then
      while IFS= read -r line; do echo "$md:$line"; hits=$((hits + 1)); done <<<"$out"
    fi
  done
  echo "$hits" >&3
}

fixture=$(mktemp -d)
trap 'rm -rf "$fixture"' EXIT
mkdir -p "$fixture/docs" "$fixture/.ci"
printf '# Guide\n\n## Two words\n\nSee [the model](model.md#two-words), [here](#two-words), [gone](gone.md) and [nowhere](model.md#none).\n' >"$fixture/docs/guide.md"
printf '# Model\n\n## Two words\n\nText, issue %s and #%s.\n' 12 7 >"$fixture/docs/model.md"
printf 'see %s\n' "MODEL""-NOTES.md" >"$fixture/src.cpp"
printf 'see %s\n' "../shar""ed/x" >"$fixture/.ci/run"   # .ci/ is exempt

case "$mode" in
  outside)
    scan_outside "$fixture" 3>"$fixture.count" >/dev/null
    read -r files hits <"$fixture.count"
    rm -f "$fixture.count"
    if [ "$files" -ne 3 ] || [ "$hits" -ne 1 ]; then
      echo "self-check failed: expected 3 files scanned and 1 reference (src.cpp), got $files and $hits"
      exit 1
    fi
    report=$(scan_outside "$root" 3>"$fixture.count")
    read -r files hits <"$fixture.count"
    what="tracked files"; git -C "$root" rev-parse --is-inside-work-tree >/dev/null 2>&1 || what="files"
    echo "checked $files files (all $what but .ci/) for references outside the repository: $hits found"
    if [ "$hits" -ne 0 ]; then echo "$report"; exit 1; fi
    ;;
  links)
    scan_links "$fixture" docs/guide.md 3>"$fixture.count" >/dev/null
    read -r links anchored broken <"$fixture.count"
    if [ "$links" -ne 4 ] || [ "$anchored" -ne 3 ] || [ "$broken" -ne 2 ]; then
      echo "self-check failed: expected 4 links, 3 with anchors, 2 broken; got $links, $anchored, $broken"
      exit 1
    fi
    mds=(README.md)
    while IFS= read -r f; do mds+=("$f"); done < <(cd "$root" && ls docs/*.md)
    report=$(scan_links "$root" "${mds[@]}" 3>"$fixture.count")
    read -r links anchored broken <"$fixture.count"
    echo "checked $links relative links ($anchored with an anchor) in ${#mds[@]} Markdown files: $broken broken"
    unlinked=0
    for f in "${mds[@]:1}"; do
      if ! grep -qF "]($f" "$root/README.md"; then echo "README.md does not link to $f"; unlinked=$((unlinked + 1)); fi
    done
    echo "$(( ${#mds[@]} - 1 - unlinked )) of $(( ${#mds[@]} - 1 )) docs pages linked from README.md"
    if [ "$broken" -ne 0 ] || [ "$unlinked" -ne 0 ]; then echo "$report"; exit 1; fi
    ;;
  numbers)
    scan_numbers "$fixture" docs/model.md docs/guide.md 3>"$fixture.count" >/dev/null
    read -r hits <"$fixture.count"
    if [ "$hits" -ne 1 ]; then echo "self-check failed: expected 1 line with numbers (model.md), got $hits"; exit 1; fi
    mds=(README.md)
    while IFS= read -r f; do mds+=("$f"); done < <(cd "$root" && ls docs/*.md)
    report=$(scan_numbers "$root" "${mds[@]}" 3>"$fixture.count")
    read -r hits <"$fixture.count"
    echo "checked ${#mds[@]} Markdown files for issue, session and #NN numbers: $hits lines found"
    if [ "$hits" -ne 0 ]; then echo "$report"; exit 1; fi
    ;;
  *)
    echo "unknown mode $mode (outside, links or numbers)"
    exit 2
    ;;
esac
