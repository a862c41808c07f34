#!/bin/sh
# Quick start, command 1: installs what it needs, builds the camproj tool and runs it on the
# chessboard photographs and calibration that Debian's opencv-doc package ships. It
# undistorts every view, and projects the board's inner corners with each view's pose onto
# the original and the undistorted photographs. Then a point cloud: a dense cloud of the
# board's plane, posed by view 0, is coloured from its photograph (occlusion-aware, with a
# card in front of the board hiding part of it), rendered into a depth image, and turned
# back into a cloud through the lens; the same plane is coloured from all the photographs
# with their poses, each point from the nearest view that sees it. Then the calibration's report (camproj inspect: the
# lens, what undistortion keeps, the views). Last, a video pipeline: the photographs as a
# 2-frames-a-second sequence through GStreamer, undistorted by the camprojundistort element
# and encoded into an AVI. Pictures, clouds and the video go to the folder given as the
# argument (default: camproj-example/ in the working directory).
set -eu
out="${1:-camproj-example}"
root="$(cd "$(dirname "$0")/.." && pwd)"
. "$root/tools/scripts/deps.sh"
# shellcheck disable=SC2086
camproj_install_packages $CAMPROJ_BUILD_PACKAGES opencv-doc gstreamer1.0-tools \
    gstreamer1.0-plugins-base gstreamer1.0-plugins-good gstreamer1.0-libav
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release -DCAMPROJ_BUILD_TOOLS=ON >/dev/null
cmake --build "$root/build" --parallel "$(nproc)" --target camproj_tool gstcamproj >/dev/null
camproj="$root/build/tools/camproj"
data=/usr/share/doc/opencv-doc/examples/data
calib="$data/left_intrinsics.yml"

"$camproj" info
echo
rm -rf "$out"
mkdir -p "$out/undistorted" "$out/corners" "$out/cloud"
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
echo "a point cloud of the board's plane through view 0 (left01.jpg):"
# The plane z = 0 of the board, a point every 0.5 mm from one square before the first inner
# corner to one after the last, and a 5 cm card 5 cm in front of it.
awk 'BEGIN { for (y = -100; y <= 350; y++) for (x = -100; x <= 500; x++) printf "%.4f %.4f 0\n", x / 2000, y / 2000;
             for (y = 0; y <= 100; y++) for (x = 0; x <= 100; x++) printf "%.4f %.4f -0.05\n", 0.05 + x / 2000, 0.05 + y / 2000 }' \
    >"$out/cloud/plane.txt"
"$camproj" colorize --calib "$calib" --view 0 --points "$out/cloud/plane.txt" --image "$data/left01.jpg" \
    -o "$out/cloud/coloured.ply" 2>&1 | sed 's/^camproj /  /'
"$camproj" project --calib "$calib" --view 0 --points "$out/cloud/coloured.ply" \
    --depth "$out/cloud/depth.png" --splat 1 2>&1 | sed 's/^camproj /  /'
"$camproj" cloud --calib "$calib" --view 0 --depth "$out/cloud/depth.png" --image "$data/left01.jpg" \
    -o "$out/cloud/back.ply" 2>&1 | sed 's/^camproj /  /'
echo
echo "the board's plane coloured from all $view photographs with their poses (each point from the"
echo "nearest view that sees it):"
# The photographs named by OpenCV's image list, in its folder.
"$camproj" colorize --calib "$calib" --views all --image-list "$data/calibration.yml" \
    --points "$out/cloud/plane.txt" -o "$out/cloud/coloured_views.ply" 2>&1 | sed 's/^camproj /  /'
echo
echo "what the calibration means:"
"$camproj" inspect --calib "$calib" -o "$out/report.png" 2>&1 | sed 's/^camproj /  /'
echo
echo "a video pipeline (GStreamer): the photographs as a sequence, undistorted by camprojundistort:"
mkdir -p "$out/video"
# left10.jpg does not exist: the sequence is left01 ... left09.
GST_PLUGIN_PATH="$root/build/gst" gst-launch-1.0 -q \
    multifilesrc location="$data/left%02d.jpg" index=1 stop-index=9 caps=image/jpeg,framerate=2/1 \
    ! jpegdec ! videoconvert ! video/x-raw,format=I420 \
    ! camprojundistort calibration="$calib" \
    ! avenc_mpeg4 bitrate=4000000 ! avimux ! filesink location="$out/video/undistorted.avi"
echo "  9 frames of 640x480 I420 into $out/video/undistorted.avi"
echo
echo "camproj: $view views of $calib"
echo "  undistorted photographs:            $out/undistorted/left*.jpg"
echo "  corners on the original photographs: $out/corners/left*_original.png"
echo "  corners on the undistorted ones:     $out/corners/left*_undistorted.png"
echo "  projected corners (u,v,depth,status): $out/corners/left*.csv"
echo "  the board's plane, coloured (PLY):    $out/cloud/coloured.ply (the squares black and"
echo "                                        white; the points the card hides black, visible 0)"
echo "  its depth image (16-bit millimetres): $out/cloud/depth.png"
echo "  back to a cloud, with colours (PLY):  $out/cloud/back.ply"
echo "  coloured from every view (PLY, with each point's view): $out/cloud/coloured_views.ply"
echo "  the calibration drawn (camproj inspect): $out/report.png"
echo "  the photographs as a video, undistorted by GStreamer's camprojundistort: $out/video/undistorted.avi"
