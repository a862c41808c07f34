#!/bin/sh
# End-to-end tests of the camproj tool, one CTest test per case:
#   test_cli.sh CASE      CASE: usage, info, convert, project, undistort, inspect, bench
# Environment (set by tests/cli/CMakeLists.txt): CAMPROJ (the tool), CLI_CHECK (the checker,
# cli_check.cpp), INSPECT_CHECK (inspect_check.cpp), DATA (opencv-doc's examples/data),
# VERSION, WORK (a scratch folder).
# CAMPROJ_TEST_REQUIRE_SAMPLES=1 makes missing sample photographs a failure, not a skip;
# CLI_SANITIZED=1 (the sanitizer build) leaves out the checks that only repeat OpenCV's work.
set -u
case_name="$1"
work="$WORK/$case_name"
rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 1
calib="$DATA/left_intrinsics.yml"
failures=0

if [ ! -f "$calib" ] || [ ! -f "$DATA/left01.jpg" ]; then
    if [ "${CAMPROJ_TEST_REQUIRE_SAMPLES:-0}" != "0" ]; then
        echo "FAIL: $DATA has no left_intrinsics.yml / left01.jpg (install opencv-doc)"
        exit 1
    fi
    echo "skipped: $DATA has no sample photographs (install opencv-doc)"
    exit 77
fi

fail() {
    echo "FAIL: $*"
    failures=$((failures + 1))
}

# expect STATUS TEXT COMMAND...: runs the command, checks its exit status and that its
# standard error (or output) contains TEXT.
expect() {
    want="$1"
    text="$2"
    shift 2
    "$@" >out.txt 2>err.txt
    got=$?
    if [ "$got" != "$want" ]; then
        fail "exit $got (expected $want): $*"
        sed 's/^/    /' err.txt
    elif [ -n "$text" ] && ! grep -qF -- "$text" err.txt out.txt; then
        fail "no \"$text\" in the messages of: $*"
        sed 's/^/    /' err.txt
    else
        echo "ok ($got): $*"
        [ -s err.txt ] && [ "$want" != 0 ] && sed 's/^/    /' err.txt
    fi
}

# ok COMMAND...: the command must succeed.
ok() {
    if "$@"; then echo "ok: $*"; else fail "$*"; fi
}

case "$case_name" in
usage)
    expect 2 "usage: camproj COMMAND" "$CAMPROJ"
    expect 2 'unknown command "frobnicate"' "$CAMPROJ" frobnicate
    expect 0 "camproj $VERSION" "$CAMPROJ" --version
    for cmd in info undistort project colorize cloud convert inspect bench; do
        expect 0 "usage: camproj $cmd" "$CAMPROJ" "$cmd" --help
    done
    expect 2 "unknown option --frob" "$CAMPROJ" undistort --frob
    expect 2 "--calib FILE is required" "$CAMPROJ" undistort "$DATA/left01.jpg" -o x.png
    expect 2 "-o OUT is required" "$CAMPROJ" undistort --calib "$calib" "$DATA/left01.jpg"
    expect 2 "--interp: expected nearest, linear or cubic" "$CAMPROJ" undistort --calib "$calib" \
        --interp bogus "$DATA/left01.jpg" -o x.png
    expect 2 "--alpha must lie in [0, 1]" "$CAMPROJ" undistort --calib "$calib" --alpha 2 "$DATA/left01.jpg" -o x.png
    expect 2 "exclude each other" "$CAMPROJ" undistort --calib "$calib" --alpha 0 --balance 0 "$DATA/left01.jpg" -o x.png
    expect 2 "give either --points" "$CAMPROJ" project --calib "$calib"
    expect 2 "--view and --rvec/--tvec exclude each other" "$CAMPROJ" project --calib "$calib" --board \
        --view 1 --rvec 0,0,0 --tvec 0,0,1
    expect 2 "--rvec: expected X,Y,Z" "$CAMPROJ" project --calib "$calib" --board --rvec 1,2 --tvec 0,0,1
    expect 2 "--backend: expected auto, cpu or vulkan" "$CAMPROJ" project --calib "$calib" --board --backend gpu
    expect 2 "--depth: expected a .png or .tif" "$CAMPROJ" project --calib "$calib" --board --depth d.jpg
    expect 2 "--view: expected an integer" "$CAMPROJ" project --calib "$calib" --board --view -1
    expect 2 "--image is required" "$CAMPROJ" colorize --calib "$calib" --points p.txt -o c.ply
    expect 2 "--tolerance shapes the occlusion test, which --all turns off" "$CAMPROJ" colorize \
        --calib "$calib" --points p.txt --image "$DATA/left01.jpg" -o c.ply --all --tolerance 1
    expect 2 "--view and --rvec/--tvec exclude each other" "$CAMPROJ" colorize --calib "$calib" \
        --points p.txt --image "$DATA/left01.jpg" -o c.ply --view 1 --rvec 0,0,0 --tvec 0,0,1
    expect 2 "--scale reads a 16-bit PNG" "$CAMPROJ" cloud --calib "$calib" --depth d.tiff --scale 1000 -o c.ply
    expect 2 "--depth: expected a .png or .tif" "$CAMPROJ" cloud --calib "$calib" --depth d.jpg -o c.ply
    expect 2 "--frame: expected world or camera" "$CAMPROJ" cloud --calib "$calib" --depth d.png --frame up -o c.ply
    expect 2 "expected IN and OUT" "$CAMPROJ" convert "$calib"
    expect 2 "--to: expected one of opencv-yaml, opencv-json, ros, colmap, kalibr, basalt, got \"xml\"" "$CAMPROJ" convert "$calib" x.xml --to xml
    expect 2 "cannot tell the format" "$CAMPROJ" convert "$calib" x.xml
    expect 2 "expected projection, undistortion, models or all" "$CAMPROJ" bench bogus
    expect 2 "takes no arguments" "$CAMPROJ" info extra
    # Failed operations: exit 1, and the message names the file and the problem.
    expect 1 "nonexistent.yml: cannot open" "$CAMPROJ" project --calib nonexistent.yml --board
    printf '%%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1, 0, 2, 0, 1, 2, 0, 0 ]\n' >bad.yml
    expect 1 "bad.yml:7: camera_matrix: expected 9 numbers (3 x 3), found 8" "$CAMPROJ" project --calib bad.yml --board
    expect 1 "bad.yml:7:" "$CAMPROJ" convert bad.yml good.json
    expect 1 "--view 99 but the file has 13 views" "$CAMPROJ" project --calib "$calib" --view 99 --board
    expect 1 "missing.jpg: no such file or folder" "$CAMPROJ" undistort --calib "$calib" missing.jpg -o x.png
    echo "not an image" >fake.png
    expect 1 "fake.png: cannot read the image" "$CAMPROJ" undistort --calib "$calib" fake.png -o x.png
    # A truncated JPEG, one with damaged entropy-coded data, a truncated PNG: errors, with
    # nothing written (libjpeg alone would only warn and fill the picture with grey).
    head -c 20000 "$DATA/left01.jpg" >truncated.jpg
    expect 1 "truncated.jpg: the JPEG file is corrupt or truncated (Premature end of JPEG file)" \
        "$CAMPROJ" undistort --calib "$calib" truncated.jpg -o damaged_out.png
    size=$(wc -c <"$DATA/left01.jpg")
    { head -c $((size / 2)) "$DATA/left01.jpg"; printf '\377\023%.0s' $(seq 20); tail -c $((size / 2 - 40)) "$DATA/left01.jpg"; } >corrupt.jpg
    expect 1 "corrupt.jpg: the JPEG file is corrupt or truncated" \
        "$CAMPROJ" undistort --calib "$calib" corrupt.jpg -o damaged_out.png
    ok "$CAMPROJ" undistort --calib "$calib" "$DATA/left01.jpg" -o whole.png
    head -c 30000 whole.png >truncated.png
    expect 1 "truncated.png: cannot read the image" \
        "$CAMPROJ" undistort --calib "$calib" truncated.png -o damaged_out.png
    expect 1 "truncated.jpg: the JPEG file is corrupt or truncated" \
        "$CAMPROJ" project --calib "$calib" --board --overlay truncated.jpg -O damaged_out.png
    [ -e damaged_out.png ] && fail "a damaged image gave an output file"
    # Hostile files of every kind the tool reads: each an error (exit 1) naming the file,
    # never a crash, a hang or an output file. Calibrations: empty, binary bytes, a NaN or
    # overflowing focal length, a negative or absurd image size, a camera matrix of 81 numbers.
    : >empty.yml
    head -c 4096 "$CAMPROJ" >binary.yml
    for spec in "nan:[ .nan, 0, 320, 0, 500, 240, 0, 0, 1 ]:640:480" \
        "overflow:[ 1e400, 0, 320, 0, 500, 240, 0, 0, 1 ]:640:480" \
        "negative:[ 500, 0, 320, 0, 500, 240, 0, 0, 1 ]:-640:480" \
        "absurd:[ 500, 0, 320, 0, 500, 240, 0, 0, 1 ]:99999999999:480" \
        "long:[ $(seq -s ', ' 1 81) ]:640:480"; do
        name=${spec%%:*}
        rest=${spec#*:}
        data=${rest%%:*}
        rest=${rest#*:}
        printf '%%YAML:1.0\n---\nimage_width: %s\nimage_height: %s\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: %s\n' \
            "${rest%%:*}" "${rest#*:}" "$data" >"hostile_$name.yml"
    done
    for f in empty.yml binary.yml hostile_nan.yml hostile_overflow.yml hostile_negative.yml \
        hostile_absurd.yml hostile_long.yml; do
        expect 1 "$f" "$CAMPROJ" undistort --calib "$f" "$DATA/left01.jpg" -o hostile_out.png
        expect 1 "$f" "$CAMPROJ" project --calib "$f" --points - -o hostile_out.csv
        expect 1 "$f" "$CAMPROJ" convert "$f" hostile_out.json
        if grep -q "\\$(printf '\177')" err.txt; then fail "$f: raw bytes in the message"; fi
    done
    # Point files: binary bytes, a PLY claiming 10^12 vertices, a binary PLY cut short,
    # numbers beyond double, a line of 100000 digits.
    head -c 4096 "$CAMPROJ" >binary.csv
    printf 'ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 1\n' >huge.ply
    { printf 'ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nproperty float y\nproperty float z\nend_header\n'; head -c 100 /dev/zero; } >short.ply
    printf '1e999,0,1\n' >overflow.csv
    { printf '1,2,'; head -c 100000 /dev/zero | tr '\0' '7'; printf '\n'; } >digits.csv
    for f in binary.csv huge.ply short.ply overflow.csv digits.csv; do
        expect 1 "$f" "$CAMPROJ" project --calib "$calib" --points "$f" -o hostile_out.csv
    done
    # Ambiguous PLY headers: a property twice (which column is x?), a second vertex element
    # (which one holds the points?). Each names the file and the header line.
    printf 'ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float x\nproperty float z\nend_header\n1 2 3 4\n' >twice_x.ply
    expect 1 'twice_x.ply:6: property "x" appears twice in element "vertex" (the first at line 4)' \
        "$CAMPROJ" project --calib "$calib" --points twice_x.ply -o hostile_out.csv
    printf 'ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 1\n0 0 2\n' >two_vertex.ply
    expect 1 'two_vertex.ply:7: a second element "vertex" (the first at line 3)' \
        "$CAMPROJ" project --calib "$calib" --points two_vertex.ply -o hostile_out.csv
    for out in hostile_out.png hostile_out.csv hostile_out.json; do
        [ -e "$out" ] && fail "a hostile input gave an output file ($out)"
    done
    # Image files fail in the tool's words, never with OpenCV's exception text: a PNG whose
    # header claims 100000 x 100000 pixels, an unknown extension, a missing folder, a full
    # disk.
    printf '\211\120\116\107\015\012\032\012\000\000\000\015\111\110\104\122\000\001\206\240\000\001\206\240\010\000\000\000\000\215\071\124\024' >huge.png
    expect 1 "huge.png: cannot" "$CAMPROJ" undistort --calib "$calib" huge.png -o x.png
    expect 1 "x.xyz: cannot write the undistorted image: unknown image extension" \
        "$CAMPROJ" undistort --calib "$calib" "$DATA/left01.jpg" -o x.xyz
    expect 1 "no/such/folder/x.png: cannot write the undistorted image: the folder no/such/folder does not exist" \
        "$CAMPROJ" undistort --calib "$calib" "$DATA/left01.jpg" -o no/such/folder/x.png
    ln -sf /dev/full full.png
    expect 1 "full.png: cannot write the undistorted image: No space left on device" \
        "$CAMPROJ" undistort --calib "$calib" "$DATA/left01.jpg" -o full.png
    if grep -q "OpenCV(" err.txt; then fail "a message is OpenCV's exception text"; fi
    expect 1 "calibrates 640x480 images" "$CAMPROJ" undistort --calib "$calib" "$DATA/HappyFish.jpg" -o x.png
    expect 1 "x.png: refusing to overwrite an input" sh -c "cp '$DATA/left01.jpg' x.png && '$CAMPROJ' undistort --calib '$calib' x.png -o x.png"
    printf 'x,y,z\n1,2,3\n1,2\n' >pts.csv
    expect 1 "pts.csv:3: expected a point" "$CAMPROJ" project --calib "$calib" --points pts.csv
    printf '1 FOV 640 480 500 500 320 240 0.9\n' >cameras.txt
    expect 1 "OpenCV YAML/JSON has no camera for the lens fov (it holds none, brown_conrady, kannala_brandt)" "$CAMPROJ" convert cameras.txt out.yml
    printf '%%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500, 1.5, 320, 0, 500, 240, 0, 0, 1 ]\n' >skew.yml
    expect 1 "COLMAP cameras have no skew" "$CAMPROJ" convert skew.yml cameras_out.txt
    expect 1 "skew.yml: --board needs board_width, board_height and square_size" "$CAMPROJ" project --calib skew.yml --board
    ;;

info)
    expect 0 "camproj $VERSION" "$CAMPROJ" info
    grep -q "^backends compiled in: cpu" out.txt || fail "info: no backends line"
    grep -q "^auto chooses: " out.txt || fail "info: no auto line"
    grep -Eq "^cpu backend: [0-9]+ threads, vectorised loops: (baseline|sse4\.2|avx2|avx512)$" out.txt ||
        fail "info: no cpu backend line with the vectorised loops' level"
    CAMPROJ_CPU_SIMD=baseline "$CAMPROJ" info | grep -q "vectorised loops: baseline$" ||
        fail "info: CAMPROJ_CPU_SIMD=baseline is not what runs"
    grep -q "^vulkan devices: " out.txt || fail "info: no vulkan devices line"
    cat out.txt
    ;;

convert)
    # Between every pair of formats and back, without loss: the files themselves come back
    # byte for byte, and cv::FileStorage reads camproj's OpenCV files to the same bits.
    ok "$CAMPROJ" convert "$calib" a.json
    ok "$CAMPROJ" convert a.json b.yml
    ok "$CAMPROJ" convert b.yml a2.json
    ok cmp a.json a2.json
    ok "$CLI_CHECK" same-calibration "$calib" b.yml
    ok "$CLI_CHECK" filestorage a.json "$calib"
    ok "$CLI_CHECK" filestorage b.yml "$calib"
    ok "$CAMPROJ" convert b.yml c.yaml --to ros
    ok "$CLI_CHECK" same-calibration "$calib" c.yaml camera
    ok "$CAMPROJ" convert c.yaml e.yml
    ok "$CAMPROJ" convert e.yml f.yaml --to ros
    ok cmp c.yaml f.yaml
    ok "$CAMPROJ" convert c.yaml --from ros d.txt
    ok "$CLI_CHECK" same-calibration "$calib" d.txt camera
    grep -q "^1 FULL_OPENCV 640 480 " d.txt || fail "d.txt: not a FULL_OPENCV camera: $(tail -1 d.txt)"
    ok "$CAMPROJ" convert d.txt g.json
    ok "$CAMPROJ" convert g.json h.txt
    ok cmp d.txt h.txt
    ok "$CAMPROJ" convert h.txt i.yaml --to ros
    ok cmp c.yaml i.yaml
    # Rigs: a Basalt calibration (IMU frame) to a Kalibr camchain and back to the same
    # cameras; one camera of it into COLMAP; a one-camera file into a camchain.
    printf '{"value0": {"T_imu_cam": [{"px": -0.05, "py": 0.004, "pz": 0.01, "qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0}, {"px": 0.05, "py": 0.0, "pz": 0.0, "qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0}], "intrinsics": [{"camera_type": "ds", "intrinsics": {"fx": 349.7, "fy": 349.6, "cx": 365.8, "cy": 250.1, "xi": -0.2, "alpha": 0.59}}, {"camera_type": "kb4", "intrinsics": {"fx": 380.1, "fy": 380.2, "cx": 324.3, "cy": 245.6, "k1": 0.003, "k2": 0.001, "k3": -0.002, "k4": 0.0004}}], "resolution": [[752, 480], [640, 480]]}}\n' >basalt.json
    ok "$CAMPROJ" convert basalt.json camchain.yaml
    grep -q "camera_model: ds" camchain.yaml || fail "camchain.yaml: no ds camera"
    grep -q "T_cam_imu:" camchain.yaml || fail "camchain.yaml: the IMU frame was lost"
    ok "$CAMPROJ" convert camchain.yaml basalt2.json
    ok "$CAMPROJ" convert basalt2.json camchain2.yaml
    ok cmp camchain.yaml camchain2.yaml
    ok "$CAMPROJ" convert camchain.yaml cam1.txt --camera 1
    grep -q "^1 OPENCV_FISHEYE 640 480 " cam1.txt || fail "cam1.txt: $(tail -1 cam1.txt)"
    expect 1 "the rig has 2 cameras" "$CAMPROJ" convert camchain.yaml x.txt --camera 5
    expect 1 "COLMAP has no camera for the lens double_sphere" "$CAMPROJ" convert basalt.json cam0.txt
    ok "$CAMPROJ" convert cam1.txt single.yaml --to kalibr
    grep -q "distortion_model: equidistant" single.yaml || fail "single.yaml: not a camchain"
    expect 1 "Kalibr's radtan has k1 k2 p1 p2 only" "$CAMPROJ" convert d.txt bad.yaml --to kalibr
    # A lens a format cannot hold is named by its name, never its enum number.
    printf 'cam0:\n  camera_model: omni\n  intrinsics: [0.8, 400, 400, 320, 240]\n  distortion_model: radtan\n  distortion_coeffs: [0.01, 0, 0, 0]\n  resolution: [640, 480]\n' >omni.yaml
    expect 1 "Basalt has no camera for the lens mei" "$CAMPROJ" convert omni.yaml omni.json
    grep -q "model [0-9]" err.txt && fail "a lens named by its number: $(cat err.txt)"
    ;;

project)
    for view in 0 5 12; do
        ok "$CAMPROJ" project --calib "$calib" --view "$view" --board -o "view$view.csv"
        ok "$CLI_CHECK" project "$calib" "$view" "view$view.csv"
    done
    # --rvec / --tvec give the same pose as --view.
    pose=$("$CLI_CHECK" view-pose "$calib" 5)
    ok "$CAMPROJ" project --calib "$calib" --rvec "${pose% *}" --tvec "${pose#* }" --board -o pose5.csv
    ok cmp view5.csv pose5.csv
    # Two outputs that are one file, however spelled: refused before anything is written,
    # whether the file exists yet or not.
    mkdir -p sub
    ln -s sub linkdir
    for pair in "d.tiff ./d.tiff" "d.tiff sub/../d.tiff" "sub/d.tiff linkdir/d.tiff"; do
        expect 2 "name the same file" "$CAMPROJ" project --calib "$calib" --board \
            --depth "${pair% *}" --index "${pair#* }"
        [ -e "${pair% *}" ] && fail "an output was written: ${pair% *}"
    done
    expect 2 "-o o.tiff and --depth ./o.tiff name the same file" "$CAMPROJ" project --calib "$calib" \
        --board -o o.tiff --depth ./o.tiff
    : >existing.tiff
    ln existing.tiff hard.tiff
    ln -s existing.tiff soft.tiff
    ln -s not_yet.tiff dangling.tiff
    expect 2 "name the same file" "$CAMPROJ" project --calib "$calib" --board --depth existing.tiff --index hard.tiff
    expect 2 "name the same file" "$CAMPROJ" project --calib "$calib" --board --depth soft.tiff --index existing.tiff
    expect 2 "name the same file" "$CAMPROJ" project --calib "$calib" --board --depth dangling.tiff --index not_yet.tiff
    [ -s existing.tiff ] && fail "existing.tiff was written"
    [ -e not_yet.tiff ] && fail "not_yet.tiff was written"
    # Clouds from CSV, PLY and standard input, written as CSV, PLY and raw float32.
    ok "$CLI_CHECK" make-points cloud.csv 10001
    ok "$CLI_CHECK" make-points cloud.ply 10001
    # (The cloud is in the camera frame: the identity pose.)
    ok "$CAMPROJ" project --calib "$calib" --points cloud.csv -o cpu.csv --backend cpu
    ok sh -c "'$CAMPROJ' project --calib '$calib' --points - <cloud.csv >stdin.csv"
    ok cmp cpu.csv stdin.csv
    ok "$CAMPROJ" project --calib "$calib" --points cloud.ply -o ply.csv --backend cpu
    ok "$CLI_CHECK" same-csv cpu.csv ply.csv 1e-3
    # An ASCII PLY whose x, y, z come after 17 other properties (more than 16 properties
    # used to be refused with a false message), against the same points as text.
    {
        printf 'ply\nformat ascii 1.0\nelement vertex 3\n'
        for k in $(seq 0 16); do printf 'property float a%s\n' "$k"; done
        printf 'property float x\nproperty float y\nproperty float z\nend_header\n'
        for row in "0.1 0.2 2" "-0.3 0.1 3" "0 0 1.5"; do
            for k in $(seq 0 16); do printf '%s ' "$k"; done
            printf '%s\n' "$row"
        done
    } >wide.ply
    printf '0.1 0.2 2\n-0.3 0.1 3\n0 0 1.5\n' >wide.txt
    ok "$CAMPROJ" project --calib "$calib" --points wide.ply -o wide_ply.csv --backend cpu
    ok "$CAMPROJ" project --calib "$calib" --points wide.txt -o wide_txt.csv --backend cpu
    ok cmp wide_ply.csv wide_txt.csv
    # A file without a single point is refused, with its line; raw bytes are escaped.
    printf 'hello world\n' >words.txt
    expect 1 'words.txt:1: the file holds no points: its only line, "hello world", is not a point' \
        "$CAMPROJ" project --calib "$calib" --points words.txt -o none.csv
    printf '0;0;1\n' >semicolons.txt
    expect 1 'semicolons.txt:1: the file holds no points: its only line, "0;0;1"' \
        "$CAMPROJ" project --calib "$calib" --points semicolons.txt -o none.csv
    printf '1 2 3\n\001\377\033[31m 5\n' >binary.txt
    expect 1 'binary.txt:2: expected a point "x y z" or "x,y,z" (three numbers), found "\x01\xff\x1b[31m 5"' \
        "$CAMPROJ" project --calib "$calib" --points binary.txt -o none.csv
    if grep -q "$(printf '\033')" err.txt; then fail "a message echoed a raw escape byte"; fi
    # No output replaces an input, however it is named, and the input is left as it was.
    cp wide.txt keep.txt
    cp "$calib" keep.yml
    cp "$DATA/left01.jpg" keep.jpg
    expect 1 "refusing to overwrite the points file" \
        "$CAMPROJ" project --calib "$calib" --points keep.txt -o ./keep.txt
    expect 1 "refusing to overwrite the calibration" \
        "$CAMPROJ" project --calib keep.yml --points wide.txt -o keep.yml
    ln -sf keep.yml keep_link.yml
    expect 1 "refusing to overwrite the calibration" \
        "$CAMPROJ" project --calib keep.yml --points wide.txt --depth keep_link.yml.png -o keep_link.yml
    expect 1 "refusing to overwrite the overlay's image" \
        "$CAMPROJ" project --calib "$calib" --board --overlay keep.jpg -O keep.jpg
    expect 1 "refusing to overwrite the calibration it converts" "$CAMPROJ" convert keep.yml keep.yml
    ok cmp keep.txt wide.txt
    ok cmp keep.yml "$calib"
    ok cmp keep.jpg "$DATA/left01.jpg"
    # Sizes a file decides are checked before anything is allocated for them: a board of
    # 10^10 corners is refused by the reader, a 2147483647-square depth image by the tool.
    printf '%%YAML:1.0\n---\ncamera_matrix: [500, 0, 320, 0, 500, 240, 0, 0, 1]\nboard_width: 100000\nboard_height: 100000\nsquare_size: 1\n' >huge_board.yml
    expect 1 "huge_board.yml:5: board_width x board_height: 100000 x 100000" \
        "$CAMPROJ" project --calib huge_board.yml --board -o huge.csv
    printf '%%YAML:1.0\n---\nimage_width: 2147483647\nimage_height: 2147483647\ncamera_matrix: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n' >huge_image.yml
    expect 1 "huge_image.yml: --depth: the calibration's image size 2147483647x2147483647 is larger than" \
        "$CAMPROJ" project --calib huge_image.yml --points wide.txt --depth huge.png
    for status in ok behind_camera outside_image; do
        grep -q ",$status\$" cpu.csv || fail "cpu.csv: no point with status $status"
    done
    grep -q "^nan,nan,.*,behind_camera\$" cpu.csv || fail "cpu.csv: points behind the camera are not nan"
    ok "$CAMPROJ" project --calib "$calib" --points cloud.csv -o vulkan.csv --backend vulkan
    ok "$CLI_CHECK" same-csv cpu.csv vulkan.csv 1e-3
    ok "$CAMPROJ" project --calib "$calib" --view 0 --points cloud.csv -o cloud_uv.ply
    ok "$CAMPROJ" project --calib "$calib" --view 0 --points cloud.csv -o cloud_uv.raw
    [ "$(wc -c <cloud_uv.raw)" -eq $((10001 * 12)) ] || fail "cloud_uv.raw: not 12 bytes per point"
    header=$(sed -n '/^end_header/q;p' cloud_uv.ply | wc -c)
    [ "$(wc -c <cloud_uv.ply)" -eq $((header + 11 + 10001 * 25)) ] || fail "cloud_uv.ply: not 25 bytes per point"
    # Pictures: the board on its photograph, and depth images.
    ok "$CAMPROJ" project --calib "$calib" --view 0 --board --overlay "$DATA/left01.jpg" -O board.png
    ok "$CLI_CHECK" image board.png 640 480 0 3
    ok "$CAMPROJ" project --calib "$calib" --points cloud.csv --depth depth.png
    ok "$CLI_CHECK" image depth.png 640 480 2 1
    ok "$CAMPROJ" project --calib "$calib" --points cloud.ply --depth depth.tiff
    ok "$CLI_CHECK" image depth.tiff 640 480 5 1
    # The nearest point wins a pixel: three points on the optical axis, which lands on
    # pixel (342, 236) (cx 342.28, cy 235.57), and one behind the camera.
    printf '0 0 2.5\n0 0 1.25\n0 0 4\n0 0 -1\n' >axis.txt
    ok "$CAMPROJ" project --calib "$calib" --points axis.txt --depth axis.png
    ok "$CLI_CHECK" pixel axis.png 342 236 1250
    ok "$CLI_CHECK" pixel axis.png 341 236 0
    ok "$CAMPROJ" project --calib "$calib" --points axis.txt --depth axis.tif
    ok "$CLI_CHECK" pixel axis.tif 342 236 1.25
    # The winner's index, splats, depth limits, and the Vulkan backend.
    ok "$CAMPROJ" project --calib "$calib" --points axis.txt --depth axis.tif --index axis_index.tif
    ok "$CLI_CHECK" pixel axis_index.tif 342 236 1
    ok "$CLI_CHECK" pixel axis_index.tif 341 236 -1
    ok "$CAMPROJ" project --calib "$calib" --points axis.txt --depth axis.png --splat 2 --min-depth 1.5
    ok "$CLI_CHECK" pixel axis.png 344 238 2500
    ok "$CLI_CHECK" pixel axis.png 345 238 0
    ok "$CAMPROJ" project --calib "$calib" --points axis.txt --depth axis.png --max-depth 1 --backend vulkan
    ok "$CLI_CHECK" pixel axis.png 342 236 0
    ok "$CAMPROJ" project --calib "$calib" --points axis.txt --depth axis.png --backend vulkan
    ok "$CLI_CHECK" pixel axis.png 342 236 1250
    # Clouds and photographs: the board's plane (1 mm apart, one square beyond the board),
    # coloured from view 0's photograph on both backends, where its squares must come out
    # black and white; rendered to a depth image and back to a cloud, which must lie on the
    # plane (up to where in its pixel the winning point lay: at most 0.19 mm here, and the
    # millimetres of a PNG).
    awk 'BEGIN { for (y = -50; y <= 175; y++) for (x = -50; x <= 250; x++) printf "%.3f %.3f 0\n", x / 1000, y / 1000 }' >plane.txt
    ok "$CAMPROJ" colorize --calib "$calib" --view 0 --points plane.txt --image "$DATA/left01.jpg" -o plane_rgb.ply
    ok "$CLI_CHECK" board-colors plane_rgb.ply 0.025 9 6
    ok "$CAMPROJ" colorize --calib "$calib" --view 0 --points plane.txt --image "$DATA/left01.jpg" \
        -o plane_rgb_vk.ply --backend vulkan --interp cubic
    ok "$CLI_CHECK" board-colors plane_rgb_vk.ply 0.025 9 6
    ok "$CAMPROJ" project --calib "$calib" --view 0 --points plane_rgb.ply --depth plane.tiff
    ok "$CAMPROJ" cloud --calib "$calib" --view 0 --depth plane.tiff -o plane_back.ply
    ok "$CLI_CHECK" on-plane plane_back.ply 3e-4
    ok "$CAMPROJ" project --calib "$calib" --view 0 --points plane_rgb.ply --depth plane.png --backend vulkan
    ok "$CAMPROJ" cloud --calib "$calib" --view 0 --depth plane.png --image "$DATA/left01.jpg" \
        --backend vulkan -o plane_back_rgb.ply
    ok "$CLI_CHECK" on-plane plane_back_rgb.ply 1.5e-3
    # A card 5 cm in front of the board hides part of it: those points are occluded (status
    # 6, black) unless --all colours them from the card.
    awk 'BEGIN { for (y = 0; y <= 50; y++) for (x = 0; x <= 50; x++) printf "%.3f %.3f -0.05\n", 0.05 + x / 1000, 0.05 + y / 1000 }' >card.txt
    cat plane.txt card.txt >scene.txt
    expect 0 "2601 coloured, 0 occluded" "$CAMPROJ" colorize --calib "$calib" --view 0 --points card.txt \
        --image "$DATA/left01.jpg" -o card.ply
    "$CAMPROJ" colorize --calib "$calib" --view 0 --points scene.txt --image "$DATA/left01.jpg" -o scene.ply 2>err.txt
    grep -q " 0 occluded" err.txt && fail "nothing behind the card was occluded: $(cat err.txt)"
    expect 0 " 0 occluded" "$CAMPROJ" colorize --calib "$calib" --view 0 --points scene.txt \
        --image "$DATA/left01.jpg" -o scene_all.ply --all
    # Many views: the board's plane from every photograph of the calibration with its pose,
    # each point from the view that sees it best; the squares black and white from
    # whichever view they came, and they came from several.
    set --
    for image in $(sed -n 's/^ *- *\(left[0-9]*\.jpg\) *$/\1/p' "$DATA/calibration.yml"); do
        set -- "$@" "$DATA/$image"
    done
    [ $# -eq 13 ] || fail "calibration.yml lists $# photographs, not 13"
    expect 0 "from 13 views (nearest, cpu backend)" "$CAMPROJ" colorize --calib "$calib" --views all \
        --points plane.txt -o views.ply --backend cpu "$@"
    ok "$CLI_CHECK" board-colors views.ply 0.025 9 6
    ok "$CLI_CHECK" chosen-views views.ply 13 3
    expect 0 "from 13 views (central, vulkan backend)" "$CAMPROJ" colorize --calib "$calib" \
        --views all --choose central --points plane.txt -o views_central.ply --backend vulkan "$@"
    ok "$CLI_CHECK" board-colors views_central.ply 0.025 9 6
    expect 0 "from 3 views (mean" "$CAMPROJ" colorize --calib "$calib" --views 0,4,8 --choose mean \
        --points plane.txt -o views_mean.ply "$1" "$5" "$9"
    ok "$CLI_CHECK" board-colors views_mean.ply 0.025 9 6
    # The same views as COLMAP's sparse model: cameras.txt, and images.txt with each view's
    # pose as a quaternion (from its rvec).
    mkdir -p board_sparse
    ok "$CAMPROJ" convert "$calib" board_sparse/cameras.txt --to colmap
    : >board_sparse/images.txt
    view=0
    for photo in "$@"; do
        pose=$("$CLI_CHECK" view-pose "$calib" "$view")
        echo "$pose ${photo##*/} $((view + 1))" | tr ',' ' ' | awk '{
            a = sqrt($1 * $1 + $2 * $2 + $3 * $3); s = a > 0 ? sin(a / 2) / a : 0.5
            printf "%d %.17g %.17g %.17g %.17g %s %s %s 1 %s\n\n", $8, cos(a / 2), $1 * s, $2 * s, $3 * s, $4, $5, $6, $7 }' \
            >>board_sparse/images.txt
        view=$((view + 1))
    done
    expect 0 "from 13 views (nearest" "$CAMPROJ" colorize --colmap board_sparse --images "$DATA" \
        --points plane.txt -o colmap.ply
    ok "$CLI_CHECK" board-colors colmap.ply 0.025 9 6
    ok "$CLI_CHECK" chosen-views colmap.ply 13 3
    # The photographs named by OpenCV's image list (its folder theirs), each point from the
    # view facing it most squarely (normals from the PLY), and a rig's cameras as the views
    # (a Basalt calibration whose frame is the board's).
    expect 0 "from 13 views (nearest" "$CAMPROJ" colorize --calib "$calib" --views all \
        --image-list "$DATA/calibration.yml" --points plane.txt -o listed.ply --backend cpu
    ok cmp listed.ply views.ply
    { printf 'ply\nformat ascii 1.0\nelement vertex %d\n' "$(wc -l <plane.txt)"
      printf 'property double %s\n' x y z nx ny nz
      echo end_header
      awk '{ print $1, $2, $3, 0, 0, -1 }' plane.txt; } >plane_normals.ply
    expect 0 "from 13 views (frontal" "$CAMPROJ" colorize --calib "$calib" --views all \
        --images "$DATA" --image-list "$DATA/calibration.yml" --choose frontal \
        --points plane_normals.ply -o frontal.ply
    ok "$CLI_CHECK" board-colors frontal.ply 0.025 9 6
    ok "$CLI_CHECK" chosen-views frontal.ply 13 3
    expect 1 "plane.txt: normals are read from a PLY file's nx, ny, nz" "$CAMPROJ" colorize \
        --calib "$calib" --views all --image-list "$DATA/calibration.yml" --choose frontal \
        --points plane.txt -o x.ply
    ok "$CLI_CHECK" rig-of-views "$calib" board_rig.json 0 5 9
    expect 0 "from 3 views (nearest" "$CAMPROJ" colorize --calib board_rig.json --views all \
        --points plane.txt -o rig_views.ply "$1" "$6" "${10}"
    ok "$CLI_CHECK" board-colors rig_views.ply 0.025 9 6
    ok "$CLI_CHECK" chosen-views rig_views.ply 3 3
    expect 1 "names no photographs (an \`images\` sequence): give --image-list" "$CAMPROJ" \
        colorize --calib "$calib" --views all --images "$DATA" --points plane.txt -o x.ply
    printf '%%YAML:1.0\nimages:\n  - left01.jpg\n' >short_list.yml
    expect 1 "short_list.yml names 1 photographs, not one for view 1" "$CAMPROJ" colorize \
        --calib "$calib" --views 0,1 --images "$DATA" --image-list short_list.yml \
        --points plane.txt -o x.ply
    expect 2 "not also from the command line" "$CAMPROJ" colorize --calib "$calib" --views 0 \
        --image-list short_list.yml --points plane.txt -o x.ply "$1"
    # A cloud read a part at a time (--stream): the same file as from the cloud in memory,
    # with points every view finds occluded (under a card 5 mm above the board, tested to
    # 1 mm) and with normals (frontal).
    awk 'BEGIN { for (y = 0; y <= 50; y++) for (x = 0; x <= 50; x++) printf "%.3f %.3f -0.005\n", 0.1 + x / 1000, 0.05 + y / 1000 }' >low_card.txt
    cat plane.txt low_card.txt >low_scene.txt
    expect 0 "from 13 views (nearest" "$CAMPROJ" colorize --calib "$calib" --views all \
        --image-list "$DATA/calibration.yml" --points low_scene.txt -o scene_views.ply --backend cpu
    expect 0 "from 13 views (nearest, cpu backend, 5000 points a part)" "$CAMPROJ" colorize \
        --calib "$calib" --views all --image-list "$DATA/calibration.yml" --points scene_views.ply \
        -o scene_stream.ply --backend cpu --stream --part-points 5000 --tolerance 0.001 \
        --relative-tolerance 0.001
    "$CAMPROJ" colorize --calib "$calib" --views all --image-list "$DATA/calibration.yml" \
        --points scene_views.ply -o scene_memory.ply --backend cpu --tolerance 0.001 \
        --relative-tolerance 0.001 2>err.txt || fail "$(cat err.txt)"
    grep -q " [1-9][0-9]* occluded" err.txt || fail "the scene has no occluded points: $(cat err.txt)"
    ok cmp scene_memory.ply scene_stream.ply
    ok "$CLI_CHECK" binary-ply plane_normals.ply plane_normals_bin.ply
    "$CAMPROJ" colorize --calib "$calib" --views all --image-list "$DATA/calibration.yml" \
        --choose frontal --points plane_normals_bin.ply -o frontal_memory.ply 2>/dev/null ||
        fail "frontal from memory"
    ok "$CAMPROJ" colorize --calib "$calib" --views all --image-list "$DATA/calibration.yml" \
        --choose frontal --points plane_normals_bin.ply -o frontal_stream.ply --stream \
        --part-points 30000
    ok cmp frontal_memory.ply frontal_stream.ply
    expect 1 "plane_normals.ply: an ascii PLY file" "$CAMPROJ" colorize --calib "$calib" \
        --views all --image-list "$DATA/calibration.yml" --points plane_normals.ply -o x.ply --stream
    expect 1 "scene_views.ply: the vertices have no nx, ny, nz" "$CAMPROJ" colorize --calib "$calib" \
        --views all --image-list "$DATA/calibration.yml" --points scene_views.ply -o x.ply \
        --stream --choose frontal
    expect 2 "--part-points sizes the parts of --stream" "$CAMPROJ" colorize --calib "$calib" \
        --views all --image-list "$DATA/calibration.yml" --points scene_views.ply -o x.ply \
        --part-points 10
    expect 2 "--views names 13 views but 2 photographs follow" "$CAMPROJ" colorize --calib "$calib" \
        --views all --points plane.txt -o x.ply "$1" "$2"
    expect 2 "--colmap and --views are two sources of views" "$CAMPROJ" colorize --colmap board_sparse \
        --images "$DATA" --views all --points plane.txt -o x.ply
    expect 2 "--choose, --images, --image-list and --stream are for many views" "$CAMPROJ" colorize --calib "$calib" --view 0 \
        --points plane.txt --image "$DATA/left01.jpg" -o x.ply --choose mean
    expect 1 "left99.jpg" "$CAMPROJ" colorize --calib "$calib" --views 0 --points plane.txt -o x.ply \
        "$DATA/left99.jpg"
    expect 1 "board.png: expected a 16-bit single-channel PNG" "$CAMPROJ" cloud --calib "$calib" \
        --depth board.png -o x.ply
    expect 2 "--splat shapes the image of --depth" "$CAMPROJ" project --calib "$calib" --points axis.txt --splat 1
    expect 2 "--index: expected a .tif" "$CAMPROJ" project --calib "$calib" --points axis.txt --depth a.png --index i.png
    expect 2 "--splat: expected an integer" "$CAMPROJ" project --calib "$calib" --points axis.txt --depth a.png --splat 65
    expect 2 "--max-depth must be above --min-depth" "$CAMPROJ" project --calib "$calib" --points axis.txt \
        --depth a.png --min-depth 2 --max-depth 1
    ;;

undistort)
    # One photograph to a file, on each backend: within a level of exact double bilinear.
    ok "$CAMPROJ" undistort --calib "$calib" "$DATA/left01.jpg" -o left01.png --backend cpu
    ok "$CLI_CHECK" undistort "$calib" "$DATA/left01.jpg" left01.png
    ok "$CAMPROJ" undistort --calib "$calib" "$DATA/left12.jpg" -o left12.png --backend vulkan
    ok "$CLI_CHECK" undistort "$calib" "$DATA/left12.jpg" left12.png
    # A folder into a folder, names kept; one map for all.
    mkdir -p in
    cp "$DATA/left02.jpg" "$DATA/left03.jpg" "$DATA/left04.jpg" in/
    expect 0 "undistorted 3 images into out (cpu backend, 1 map)" "$CAMPROJ" undistort --calib "$calib" in -o out --backend cpu
    for f in left02.jpg left03.jpg left04.jpg; do
        [ -s "out/$f" ] || fail "out/$f was not written"
    done
    # On a terminal (script(1) gives it one) several images get a progress bar on stderr.
    if command -v script >/dev/null 2>&1; then
        script -qec "'$CAMPROJ' undistort --calib '$calib' in -o out_tty --backend cpu" /dev/null >tty.txt 2>&1
        grep -q "\[##############################\] 3/3" tty.txt || fail "no progress bar on a terminal: $(cat tty.txt)"
        grep -q "\[#" err.txt && fail "a progress bar was drawn without a terminal"
    fi
    # 16-bit grey keeps its type; --alpha 1 changes the picture; cubic and replicate run.
    ok "$CLI_CHECK" to16 "$DATA/left01.jpg" grey16.png
    ok "$CAMPROJ" undistort --calib "$calib" grey16.png -o grey16_out.png --interp cubic --border replicate
    ok "$CLI_CHECK" image grey16_out.png 640 480 2 1
    ok "$CAMPROJ" undistort --calib "$calib" "$DATA/left01.jpg" -o alpha1.png --alpha 1
    if cmp -s alpha1.png left01.png; then fail "--alpha 1 gave the same picture as the calibrated camera"; fi
    # A wide-angle lens (COLMAP's FOV model) into an equirectangular view of the size asked
    # for, turned, on both backends; a turned view differs from the straight one.
    printf '1 FOV 640 480 250 250 320.5 240.5 1.6\n' >fov.txt
    for b in cpu vulkan; do
        ok "$CAMPROJ" undistort --calib fov.txt "$DATA/left01.jpg" -o "pano_$b.png" --view equirectangular \
            --fov 200x150 --size 400x300 --yaw 10 --backend "$b"
        ok "$CLI_CHECK" image "pano_$b.png" 400 300 0 1
    done
    ok "$CAMPROJ" undistort --calib fov.txt "$DATA/left01.jpg" -o pano_straight.png --view equirectangular \
        --fov 200x150 --size 400x300
    if cmp -s pano_cpu.png pano_straight.png; then fail "--yaw 10 gave the same panorama"; fi
    expect 2 "--view: expected pinhole, cylindrical, equirectangular or stereographic" \
        "$CAMPROJ" undistort --calib fov.txt "$DATA/left01.jpg" -o x.png --view fisheye
    expect 2 "--alpha and --balance choose a pinhole camera" \
        "$CAMPROJ" undistort --calib fov.txt "$DATA/left01.jpg" -o x.png --view cylindrical --alpha 1
    # The refusal speaks the degrees typed, and whether the bound itself is allowed.
    expect 2 "--fov 360x90: the stereographic view's horizontal field of view must be more than 0 and less than 360 degrees" \
        "$CAMPROJ" undistort --calib fov.txt "$DATA/left01.jpg" -o x.png --view stereographic --fov 360x90
    expect 2 "--fov 180x70: the pinhole view's horizontal field of view must be more than 0 and less than 180 degrees" \
        "$CAMPROJ" undistort --calib fov.txt "$DATA/left01.jpg" -o x.png --fov 180x70
    expect 2 "--fov 360x181: the equirectangular view's vertical field of view must be more than 0 and at most 180 degrees" \
        "$CAMPROJ" undistort --calib fov.txt "$DATA/left01.jpg" -o x.png --view equirectangular --fov 360x181
    ;;

inspect)
    # Every lens model through every file format: the figures against OpenCV and the models'
    # closed forms (inspect_check figures), the pictures drawn (inspect_check picture).
    # report NAME CALIB [OPTIONS...]: a PNG and --json of CALIB, both checked. Under the
    # sanitizers (CLI_SANITIZED=1) the tool runs on every input as here, but the figures'
    # OpenCV references, which the release run compares, are not computed again.
    report() {
        name="$1"
        file="$2"
        shift 2
        if "$CAMPROJ" inspect --calib "$file" "$@" -o "$name.png" --json >"$name.json" 2>err.txt; then
            echo "ok: inspect $name $*"
            [ "${CLI_SANITIZED:-0}" = 1 ] || ok "$INSPECT_CHECK" figures "$file" "$name.json"
            ok "$INSPECT_CHECK" picture "$name.png"
        else
            fail "camproj inspect --calib $file $*: $(cat err.txt)"
        fi
    }
    report opencv_yaml "$calib"
    ok "$INSPECT_CHECK" views "$calib" opencv_yaml.json
    ok "$CAMPROJ" convert "$calib" opencv.json
    report opencv_json opencv.json
    ok "$CAMPROJ" convert "$calib" ros.yaml --to ros
    report ros ros.yaml
    # COLMAP: no lens, Brown-Conrady's rational model, Kannala-Brandt and the three fisheye
    # models COLMAP has beyond OpenCV's.
    printf '1 SIMPLE_PINHOLE 640 480 500 320 240\n' >pinhole.txt
    printf '1 FULL_OPENCV 640 480 500 505 322 238 -0.1 0.02 0.001 0.0005 0.001 0.01 0 0\n' >rational.txt
    printf '1 OPENCV_FISHEYE 640 480 300 300 320 240 0.01 -0.005 0.001 0\n' >kb.txt
    printf '1 FOV 640 480 300 300 320 240 0.9\n' >fov.txt
    printf '1 THIN_PRISM_FISHEYE 640 480 300 300 320 240 0.01 0.002 0.0005 -0.0003 0.0001 0 0.0002 -0.0001\n' >prism.txt
    printf '1 RAD_TAN_THIN_PRISM_FISHEYE 640 480 300 300 320 240 0.01 0.002 0 0 0 0 0.0005 -0.0003 0.0002 0 -0.0001 0\n' >f624.txt
    # A COLMAP sparse model: the images.txt beside cameras.txt gives the views of its first
    # camera (images of camera 2 are left out), or --images names one.
    mkdir -p sparse
    printf '1 SIMPLE_RADIAL 640 480 500 320 240 -0.05\n2 PINHOLE 640 480 400 400 320 240\n' >sparse/cameras.txt
    {
        printf '# Image list with two lines of data per image:\n'
        printf '1 0.9659258262890683 0 0.25881904510252074 0 0.5 0.1 4.2 1 IMG_0001.JPG\n'
        printf '2362.39 248.498 58396 1784.7 268.254 -1\n'
        printf '2 1 0 0 0 0.25 -0.5 2 2 IMG_0002.JPG\n\n'
        printf '3 0.9238795325112867 0.3826834323650898 0 0 -1 0 3 1 IMG_0003.JPG\n\n'
    } >sparse/images.txt
    report colmap_sparse sparse/cameras.txt
    ok "$INSPECT_CHECK" views sparse/images.txt colmap_sparse.json 1
    grep -q '"view_names": \["IMG_0001.JPG", "IMG_0003.JPG"\]' colmap_sparse.json || fail "colmap_sparse.json: not the images of camera 1"
    ok "$CAMPROJ" inspect --calib pinhole.txt --images sparse/images.txt --json >colmap_images.json
    ok "$INSPECT_CHECK" views sparse/images.txt colmap_images.json 1
    printf '# x\n1 2 0 0 0 0 0 0 1 a.png\n' >bad_images.txt
    expect 1 "bad_images.txt:2: QW QX QY QZ" "$CAMPROJ" inspect --calib pinhole.txt --images bad_images.txt -o bad8.png
    # A lens that folds inside the image: its fields of view stop at the domain's edge.
    printf '1 RADIAL 640 480 250 320 240 -0.3 0.02\n' >folding.txt
    for f in pinhole rational kb fov prism f624 folding; do report "colmap_$f" "$f.txt"; done
    grep -q '"max_displacement": 0,' colmap_pinhole.json || fail "no lens, yet a displacement"
    grep -q '"clipped": true' colmap_folding.json || fail "colmap_folding.json: not clipped"
    # Rigs: a Kalibr camchain (Mei, double sphere, EUCM, and pinholes with equidistant and
    # FOV lenses, the last turned 10 degrees) and a Basalt calibration (UCM, EUCM, double sphere, KB4, radtan8), every
    # camera with the rig's layout, and one camera alone.
    {
        printf 'cam0:\n  camera_model: omni\n  intrinsics: [0.8, 300, 300, 320, 240]\n'
        printf '  distortion_model: radtan\n  distortion_coeffs: [-0.05, 0.01, 0.001, 0.0005]\n  resolution: [640, 480]\n'
        printf 'cam1:\n  camera_model: ds\n  intrinsics: [-0.17, 0.59, 158.28, 158.32, 254.9, 256.9]\n'
        printf '  distortion_model: none\n  distortion_coeffs: []\n  resolution: [512, 512]\n'
        printf '  T_cn_cnm1:\n  - [1, 0, 0, -0.1]\n  - [0, 1, 0, 0]\n  - [0, 0, 1, 0]\n  - [0, 0, 0, 1]\n'
        printf 'cam2:\n  camera_model: eucm\n  intrinsics: [0.6, 1.1, 250, 250, 320, 240]\n'
        printf '  distortion_model: none\n  distortion_coeffs: []\n  resolution: [640, 480]\n'
        printf '  T_cn_cnm1:\n  - [1, 0, 0, -0.1]\n  - [0, 1, 0, 0]\n  - [0, 0, 1, 0]\n  - [0, 0, 0, 1]\n'
        printf 'cam3:\n  camera_model: pinhole\n  intrinsics: [380, 380, 324, 245]\n'
        printf '  distortion_model: equidistant\n  distortion_coeffs: [0.003, 0.001, -0.002, 0.0004]\n  resolution: [640, 480]\n'
        printf '  T_cn_cnm1:\n  - [1, 0, 0, 0]\n  - [0, 1, 0, 0.05]\n  - [0, 0, 1, 0]\n  - [0, 0, 0, 1]\n'
        printf 'cam4:\n  camera_model: pinhole\n  intrinsics: [300, 300, 320, 240]\n'
        printf '  distortion_model: fov\n  distortion_coeffs: [0.95]\n  resolution: [640, 480]\n'
        printf '  T_cn_cnm1:\n  - [0.984807753012208, 0, 0.17364817766693033, 0.1]\n  - [0, 1, 0, 0]\n'
        printf '  - [-0.17364817766693033, 0, 0.984807753012208, 0]\n  - [0, 0, 0, 1]\n'
    } >camchain.yaml
    report kalibr camchain.yaml --camera all
    grep -q '"from": 0, "to": 1, "metres": 0.1, "degrees": 0}' kalibr.json || fail "kalibr.json: cam0 - cam1 is not 0.1 m"
    grep -q '"from": 3, "to": 4, "metres": 0.1, "degrees": 10}' kalibr.json || fail "kalibr.json: cam4 is not turned 10 degrees from cam3"
    report kalibr_cam2 camchain.yaml --camera 2
    {
        printf '{"value0": {"T_imu_cam": ['
        printf '{"px": -0.05, "py": 0.004, "pz": 0.01, "qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0}, '
        printf '{"px": 0.05, "py": 0.0, "pz": 0.0, "qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0}, '
        printf '{"px": 0.0, "py": 0.05, "pz": 0.0, "qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0}, '
        printf '{"px": 0.0, "py": -0.05, "pz": 0.0, "qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0}, '
        printf '{"px": 0.1, "py": 0.0, "pz": 0.0, "qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0}], "intrinsics": ['
        printf '{"camera_type": "ucm", "intrinsics": {"fx": 250.0, "fy": 250.0, "cx": 320.0, "cy": 240.0, "alpha": 0.6}}, '
        printf '{"camera_type": "eucm", "intrinsics": {"fx": 250.0, "fy": 250.0, "cx": 320.0, "cy": 240.0, "alpha": 0.55, "beta": 0.9}}, '
        printf '{"camera_type": "ds", "intrinsics": {"fx": 349.7, "fy": 349.6, "cx": 365.8, "cy": 250.1, "xi": -0.2, "alpha": 0.59}}, '
        printf '{"camera_type": "kb4", "intrinsics": {"fx": 380.1, "fy": 380.2, "cx": 324.3, "cy": 245.6, "k1": 0.003, "k2": 0.001, "k3": -0.002, "k4": 0.0004}}, '
        printf '{"camera_type": "pinhole-radtan8", "intrinsics": {"fx": 500.0, "fy": 500.0, "cx": 320.0, "cy": 240.0, "k1": -0.1, "k2": 0.01, "p1": 0.0005, "p2": -0.0002, "k3": 0.0, "k4": 0.0, "k5": 0.0, "k6": 0.0, "rpmax": 0.0}}], '
        printf '"resolution": [[640, 480], [640, 480], [752, 480], [640, 480], [640, 480]]}}\n'
    } >basalt.json
    report basalt_rig basalt.json --camera all
    # A 300-megapixel sensor: the maps are sampled (every 9th pixel, the centre of each 9 x 9
    # block), so memory stays bounded; the largest displacement is SIMPLE_RADIAL's closed
    # form k r^2 |n| f at the corner sample, pixel (4, 4).
    printf '1 SIMPLE_RADIAL 20000 15000 10000 9999.5 7499.5 -0.05\n' >large.txt
    ok "$CAMPROJ" inspect --calib large.txt --json -o large.png >large.json
    ok "$INSPECT_CHECK" picture large.png
    got=$(sed -n 's/.*"max_displacement": \([^,]*\),.*/\1/p' large.json)
    awk -v got="$got" 'BEGIN { x = (4 - 9999) / 1e4; y = (4 - 7499) / 1e4; r2 = x * x + y * y;
        want = 0.05 * r2 * sqrt(r2) * 1e4; d = got - want; if (d < 0) d = -d;
        printf "large sensor: max displacement %s px, closed form %.6f\n", got, want; exit d > 1e-3 }' ||
        fail "large.json: the maximum displacement is not the closed form's"
    grep -q '"max_displacement_at": \[4, 4\]' large.json || fail "large.json: not at the corner sample"
    # SVG: the same reports, well-formed XML with their parts.
    ok "$CAMPROJ" inspect --calib "$calib" -o report.svg
    ok "$INSPECT_CHECK" picture report.svg
    ok "$CAMPROJ" inspect --calib camchain.yaml --camera all -o rig.svg
    ok "$INSPECT_CHECK" picture rig.svg
    if command -v python3 >/dev/null; then
        for f in report.svg rig.svg; do
            ok python3 -c "import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])" "$f"
        done
    fi
    # Bad input: a clear error, exit 1 or 2, and nothing written.
    expect 1 "missing.yml" "$CAMPROJ" inspect --calib missing.yml -o bad1.png
    expect 1 "the rig has 5 cameras (0 to 4)" "$CAMPROJ" inspect --calib camchain.yaml --camera 5 -o bad2.png
    expect 1 "the file holds one camera" "$CAMPROJ" inspect --calib "$calib" --camera 1 -o bad3.png
    expect 2 "-o bad4.jpg: expected a .png or .svg report" "$CAMPROJ" inspect --calib "$calib" -o bad4.jpg
    expect 2 "give -o REPORT.png|REPORT.svg, --json or both" "$CAMPROJ" inspect --calib "$calib"
    expect 2 "--camera: expected an integer" "$CAMPROJ" inspect --calib "$calib" --camera first -o bad5.png
    printf '%%YAML:1.0\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n' >nosize.yml
    printf 'distortion_coefficients: !!opencv-matrix\n  rows: 1\n  cols: 5\n  dt: d\n  data: [-0.1, 0.01, 0, 0, 0]\n' >>nosize.yml
    expect 1 "no image size" "$CAMPROJ" inspect --calib nosize.yml -o bad6.png
    expect 1 "does not exist" "$CAMPROJ" inspect --calib "$calib" -o nofolder/bad7.png
    cp nosize.yml nosize.png
    expect 1 "the calibration" "$CAMPROJ" inspect --calib nosize.png -o ./nosize.png
    expect 2 "--images: a rig's file has no images" "$CAMPROJ" inspect --calib camchain.yaml --images sparse/images.txt -o bad9.png
    for f in bad1.png bad2.png bad3.png bad4.jpg bad5.png bad6.png bad8.png bad9.png nofolder; do
        [ -e "$f" ] && fail "$f was written"
    done
    cmp -s nosize.yml nosize.png || fail "nosize.png (the calibration) was overwritten"
    ;;

bench)
    expect 0 "" "$CAMPROJ" bench --quick --json
    lines=$(wc -l <out.txt)
    [ "$lines" -ge 20 ] || fail "bench --json printed $lines lines"
    pattern='^{"case": "[^"]*", "implementation": "[^"]*", "threads": [0-9]*, "median_ms": [0-9.e+-]*, "throughput": [0-9.e+-]*, "unit": "[^"]*", "comment": "[^"]*"}$'
    bad=$(grep -cv "$pattern" out.txt)
    [ "$bad" -eq 0 ] || { fail "bench --json: $bad lines are not result objects"; grep -v "$pattern" out.txt | head -3; }
    for impl in cv::projectPoints "camproj cpu" cv::remap "camproj remap, cpu" cv::undistort cv::initUndistortRectifyMap cv::omnidir::projectPoints "Mei: map, cpu"; do
        grep -qF "\"implementation\": \"$impl" out.txt || fail "bench --json: no $impl"
    done
    head -5 out.txt
    ;;

*)
    echo "unknown case $case_name"
    exit 2
    ;;
esac

if [ "$failures" -ne 0 ]; then
    echo "$failures check(s) failed"
    exit 1
fi
echo "all checks passed"
