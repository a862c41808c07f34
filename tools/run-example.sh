#!/bin/sh
# Quick start, command 1: installs what it needs, builds the camproj tool and runs it on the
# chessboard photographs and calibration that Debian's opencv-doc package ships. It
# undistorts every view, and projects the board's inner corners with each view's pose onto
# the original and the undistorted photographs. Pictures go to the folder given as the
# argument (default: camproj-example/ in the working directory).
set -eu
out="${1:-camproj-example}"
root="$(cd "$(dirname "$0")/.." && pwd)"
. "$root/tools/scripts/deps.sh"
# shellcheck disable=SC2086
camproj_install_packages $CAMPROJ_BUILD_PACKAGES opencv-doc
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release -DCAMPROJ_BUILD_TOOLS=ON >/dev/null
cmake --build "$root/build" --parallel "$(nproc)" --target camproj_tool >/dev/null
camproj="$root/build/tools/camproj"
data=/usr/share/doc/opencv-doc/examples/data
calib="$data/left_intrinsics.yml"

"$camproj" info
echo
rm -rf "$out"
mkdir -p "$out/undistorted" "$out/corners"
# The views in the order OpenCV's calibration sample calibrated them: its image list, whose
# row N is row N of extrinsic_parameters.
images=$(sed -n 's/^ *- *\(left[0-9]*\.jpg\) *$/\1/p' "$data/calibration.yml")
set --
for image in $images; do set -- "$@" "$data/$image"; done
"$camproj" undistort --calib "$calib" "$@" -o "$out/undistorted"
echo "board corners projected with each view's pose (original and undistorted photograph):"
view=0
for image in $images; do
    name="${image%.jpg}"
    summary=$("$camproj" project --calib "$calib" --view "$view" --board -o "$out/corners/$name.csv" \
        --overlay "$data/$image" -O "$out/corners/${name}_original.png" 2>&1) || { echo "$summary"; exit 1; }
    "$camproj" project --calib "$calib" --view "$view" --board --undistorted \
        --overlay "$out/undistorted/$image" -O "$out/corners/${name}_undistorted.png" 2>/dev/null
    printf '  view %2d  %s  %s\n' "$view" "$image" "${summary#camproj project: }"
    view=$((view + 1))
done
echo
echo "camproj: $view views of $calib"
echo "  undistorted photographs:            $out/undistorted/left*.jpg"
echo "  corners on the original photographs: $out/corners/left*_original.png"
echo "  corners on the undistorted ones:     $out/corners/left*_undistorted.png"
echo "  projected corners (u,v,depth,status): $out/corners/left*.csv"
