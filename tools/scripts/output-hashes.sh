#!/bin/sh
# Prints a SHA-256 of every output the camproj tool writes on the opencv-doc sample data,
# on each backend and with each interpolation: undistorted photographs, projected corners
# and overlays, a depth image, coloured and back-projected clouds. A change that must not
# change behaviour (a refactoring, a move of code) keeps this list identical:
#
#     tools/scripts/output-hashes.sh build/tools/camproj > before.txt
#     ... change, rebuild ...
#     tools/scripts/output-hashes.sh build/tools/camproj | diff before.txt -
set -eu
camproj="${1:?usage: output-hashes.sh PATH/TO/camproj}"
data=/usr/share/doc/opencv-doc/examples/data
calib="$data/left_intrinsics.yml"
# A fixed folder: the clouds' headers name the files they came from.
work="${TMPDIR:-/tmp}/camproj-output-hashes"
rm -rf "$work"
mkdir -p "$work"
awk 'BEGIN { for (y = -100; y <= 350; y++) for (x = -100; x <= 500; x++) printf "%.4f %.4f 0\n", x / 2000, y / 2000;
             for (y = 0; y <= 100; y++) for (x = 0; x <= 100; x++) printf "%.4f %.4f -0.05\n", 0.05 + x / 2000, 0.05 + y / 2000 }' \
    >"$work/plane.txt"
for backend in cpu vulkan; do
    for interp in nearest linear cubic; do
        o="$work/$backend/$interp"
        mkdir -p "$o/undistorted"
        "$camproj" undistort --calib "$calib" --interp "$interp" --backend "$backend" \
            "$data/left01.jpg" "$data/left12.jpg" -o "$o/undistorted" >/dev/null 2>&1
        "$camproj" undistort --calib "$calib" --interp "$interp" --backend "$backend" --alpha 1 \
            "$data/left02.jpg" -o "$o/undistorted" >/dev/null 2>&1
        "$camproj" colorize --calib "$calib" --view 0 --points "$work/plane.txt" --interp "$interp" \
            --backend "$backend" --image "$data/left01.jpg" -o "$o/coloured.ply" >/dev/null 2>&1
    done
    o="$work/$backend"
    "$camproj" project --calib "$calib" --view 3 --board --backend "$backend" -o "$o/corners.csv" \
        --overlay "$data/left04.jpg" -O "$o/corners.png" >/dev/null 2>&1
    "$camproj" project --calib "$calib" --view 0 --points "$o/linear/coloured.ply" --backend "$backend" \
        --depth "$o/depth.png" --splat 1 >/dev/null 2>&1
    "$camproj" project --calib "$calib" --view 0 --points "$o/linear/coloured.ply" --backend "$backend" \
        --depth "$o/depth.tif" >/dev/null 2>&1
    for frame in world camera; do
        "$camproj" cloud --calib "$calib" --view 0 --depth "$o/depth.png" --image "$data/left01.jpg" \
            --frame "$frame" --backend "$backend" -o "$o/back_$frame.ply" >/dev/null 2>&1
    done
done
(cd "$work" && find . -type f | LC_ALL=C sort | xargs sha256sum)
rm -rf "$work"
