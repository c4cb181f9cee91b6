#!/bin/sh
# ctest web.lint: every page script (eslint, Debian's package) and style sheet
# (check_css.py, python3-cssutils) of shadecheck's HTML reports, and planted
# errors in each that the linters must catch (so that the test can fail).
# Usage: lint.sh SOURCE_DIR SCRATCH_DIR
set -u
src=$1 scratch=$2
# Debian's eslint finds its modules under /usr/share/nodejs; a nodejs from
# elsewhere does not look there by itself.
export NODE_PATH=/usr/share/nodejs${NODE_PATH:+:$NODE_PATH}
cd "$src" || exit 1
for tool in eslint /usr/bin/python3; do
  command -v $tool >/dev/null || { echo "FAILED: $tool not found (make deps installs it)"; exit 1; }
done
status=0
scripts=$(ls compare/web/*.js validate/web/*.js 2>/dev/null)
styles=$(ls compare/web/*.css validate/web/*.css 2>/dev/null)
echo "eslint:" $scripts
eslint --no-eslintrc -c compare/web/eslintrc.json $scripts || status=1
/usr/bin/python3 compare/web/check_css.py $styles || status=1

# Negative controls, inside the source tree's relative paths (eslint 6 refuses
# paths outside its working folder): a scratch folder made under SCRATCH_DIR.
rm -rf "$scratch" && mkdir -p "$scratch" || exit 1
printf '(function () {\n  var unused = 1;\n  if (document.title == 2) missing_function();\n})();\n' \
  > "$scratch/bad.js"
printf 'body { colr: red; }\ntable { margin: 1em\n' > "$scratch/bad.css"
out=$(cd "$scratch" && eslint --no-eslintrc -c "$src/compare/web/eslintrc.json" bad.js 2>&1)
for rule in no-unused-vars eqeqeq no-undef; do
  case $out in *$rule*) ;; *) echo "FAILED: eslint did not report $rule in a planted error:"; echo "$out"; status=1;; esac
done
out=$(/usr/bin/python3 compare/web/check_css.py "$scratch/bad.css" 2>&1)
case $out in *colr*) ;; *) echo "FAILED: check_css.py did not report the planted 'colr':"; echo "$out"; status=1;; esac
[ $status = 0 ] && echo "web.lint: every script and style sheet is clean; planted errors are caught"
exit $status
