#!/bin/sh
# readme_section.sh FILE NAME TABLE.md - replaces the text between the lines
# "<!-- NAME:begin -->" and "<!-- NAME:end -->" in FILE with the contents of TABLE.md (written to a
# temporary file and renamed, so FILE is never half-written). Used by make size / bench-targets to
# keep the tables in port/README.md current.
set -eu
file=$1 name=$2 table=$3
grep -q "^<!-- $name:begin -->\$" "$file" && grep -q "^<!-- $name:end -->\$" "$file" || {
    echo "readme_section.sh: $file has no <!-- $name:begin/end --> markers" >&2
    exit 2
}
awk -v name="$name" -v table="$table" '
    $0 == "<!-- " name ":begin -->" { print; while ((getline line < table) > 0) print line; skip = 1; next }
    $0 == "<!-- " name ":end -->" { skip = 0 }
    !skip { print }' "$file" >"$file.tmp"
mv "$file.tmp" "$file"
