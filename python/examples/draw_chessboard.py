"""Projects a calibration target's inner corners with each view's pose and draws them.

    python3 draw_chessboard.py CALIBRATION IMAGE_LIST OUTPUT

CALIBRATION: an OpenCV calibration file with extrinsic_parameters (one pose per view) and
the board's size and square size, as OpenCV's calibration sample writes it; IMAGE_LIST: the
sample's image list (YAML, `images:`), in the order of those views. For each photograph the
corners are projected through the lens (camproj) and drawn, cv2.findChessboardCorners'
detections next to them, and the distance between the two is printed: the calibration's
reprojection error, seen per view."""
import argparse
import os

import cv2
import numpy as np

import camproj


def board_corners(board, square):
    w, h = board
    grid = np.mgrid[0:w, 0:h].T.reshape(-1, 2).astype(np.float64)
    return np.hstack([grid * square, np.zeros((w * h, 1))])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("calibration")
    p.add_argument("image_list")
    p.add_argument("output")
    args = p.parse_args(argv)
    cal = camproj.read_calibration(args.calibration)
    if not cal.views or not cal.board:
        raise SystemExit("the calibration has no views or no board size")
    fs = cv2.FileStorage(args.image_list, cv2.FILE_STORAGE_READ)
    node = fs.getNode("images")
    names = [node.at(i).string() for i in range(node.size())]
    folder = os.path.dirname(os.path.abspath(args.image_list))
    corners = board_corners(cal.board, cal.square_size)
    os.makedirs(args.output, exist_ok=True)
    ctx = camproj.Context("cpu")
    worst = 0.0
    for name, view in zip(names, cal.views):
        image = cv2.imread(os.path.join(folder, name))
        uv, _, status = view.project(corners, ctx=ctx)
        found, detected = cv2.findChessboardCorners(image, cal.board)
        line = f"{name}: {int((status == camproj.Status.OK).sum())}/{len(corners)} corners in the image"
        if found:
            gray = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
            detected = cv2.cornerSubPix(gray, detected, (11, 11), (-1, -1),
                                        (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 30, 0.01))
            detected = detected.reshape(-1, 2)
            rms = float(np.sqrt(np.mean(np.sum((uv - detected) ** 2, axis=1))))
            worst = max(worst, rms)
            line += f", {rms:.3f} px RMS from cv2's detections"
            for x, y in detected:
                cv2.drawMarker(image, (int(round(x)), int(round(y))), (255, 0, 0), cv2.MARKER_CROSS, 9)
        for (x, y), s in zip(uv, status):
            if s == camproj.Status.OK:
                cv2.circle(image, (int(round(x)), int(round(y))), 4, (0, 0, 255), 1, cv2.LINE_AA)
        cv2.imwrite(os.path.join(args.output, os.path.splitext(name)[0] + ".png"), image)
        print(line)
    print(f"worst view: {worst:.3f} px RMS")
    ctx.close()


if __name__ == "__main__":
    main()
