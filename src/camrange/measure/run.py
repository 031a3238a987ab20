"""The measure pipeline: frames -> detector -> distance engine -> (tracking) -> rows and pictures.

:func:`measure_frame` is the per-image core for API users;
:func:`measure_source` runs a whole :class:`~camrange.measure.sources.FrameSource`
with incremental output: each frame's rows are written and flushed, and its
pictures saved, before the next frame is read, so memory stays flat on long
videos and a crash or Ctrl-C loses at most the frame in flight. That frame's
rows may be written without its pictures (they follow the rows); each picture
is whole or absent (:func:`camrange.outputs.write_file`), and an output video
plays up to its last fragment, about a second before the end (:class:`VideoOut`).
"""

from __future__ import annotations

import contextlib
import importlib.util
import math
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any, Literal

import cv2
import numpy as np

from camrange.camera import Camera
from camrange.detect import Detections, Detector, GuardedDetector
from camrange.distance import (
    DistanceMethod,
    DistanceResult,
    Poi,
    PositionModel,
    SelfCal,
    SelfCalRoll,
    estimate_distances,
)
from camrange.distance.effective_range import camera_effective_range_m
from camrange.errors import CamrangeError
from camrange.measure.latest import LatestFrame
from camrange.measure.readahead import ReadAhead
from camrange.measure.selfcal import RunningSelfCal
from camrange.measure.sources import Frame, FrameSource
from camrange.measure.writers import FanoutWriter, RowWriter
from camrange.outputs import write_image
from camrange.track import TrackedDistances

__all__ = [
    "FrameResult",
    "MeasureOptions",
    "MeasureSummary",
    "camera_for_frame",
    "measure_frame",
    "measure_source",
]


@dataclass(frozen=True)
class MeasureOptions:
    """Settings of a measure run (the ``camrange measure`` flags of the same names)."""

    method: DistanceMethod = "fused"
    position_model: PositionModel = "exact"
    poi: Poi = "bottom_center"
    max_error_pct: float = 5.0
    classes: tuple[str, ...] = ()
    track: bool | None = None  # None: track videos and cameras, not image folders
    keep_frames: int = 30
    every_frame: bool = False  # cameras: measure every frame in order, not the newest (stale when slower)
    selfcal: SelfCal = "none"  # fit each frame's pitch (and roll, height) to its boxes: RunningSelfCal
    selfcal_frames: int = 1  # frames whose boxes the fit pools (this one included)
    selfcal_roll: SelfCalRoll = "ground"  # a fitted roll: the ground's tilt, or the camera's (turns boxes)


def tracks(source: FrameSource, options: MeasureOptions) -> bool:
    """Whether a run of *options* on *source* tracks: ``options.track``, by default videos and cameras."""
    return source.kind in ("video", "camera") if options.track is None else options.track


@dataclass(frozen=True)
class FrameResult:
    """What one frame produced."""

    frame: Frame
    detections: Detections
    distances: DistanceResult
    rows: list[dict[str, Any]]
    annotated: np.ndarray | None = None
    birdseye: np.ndarray | None = None


@dataclass
class MeasureSummary:
    """Totals of a run, and the items that failed (each with its reason)."""

    n_frames: int = 0
    n_objects: int = 0
    failures: list[tuple[str, str]] = field(default_factory=list)
    elapsed_s: float = 0.0  # the whole run, start-up and closing included
    first_frame_s: float = math.nan  # from the start to the first frame's rows (the detector's warm-up in it)
    last_frame_s: float = math.nan  # from the start to the last frame's rows
    interrupted: bool = False
    warnings: list[str] = field(default_factory=list)
    input_size_wh: tuple[int, int] | None = None  # the detector's network input, when it has one
    n_dropped: int = 0  # cameras: frames replaced by a newer one before they could be measured
    selfcal: dict[str, Any] | None = None  # RunningSelfCal.summary() with --selfcal, else None

    @property
    def fps(self) -> float:
        """Frames per second once running: the frames after the first over the time after it.

        The first frame carries one-off costs (onnxruntime's first run allocates
        and tunes: 0.1-0.3 s here), which would pull a short run's rate down; it
        is reported as ``first_frame_s``. A one-frame run gives ``1 / elapsed_s``.
        """
        if self.n_frames >= 2 and self.last_frame_s > self.first_frame_s:
            return (self.n_frames - 1) / (self.last_frame_s - self.first_frame_s)
        return self.n_frames / self.elapsed_s if self.elapsed_s > 0 else math.nan

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "n_frames": self.n_frames,
            "n_objects": self.n_objects,
            "n_failed": len(self.failures),
            "failures": [{"source": s, "error": e} for s, e in self.failures],
            "elapsed_s": self.elapsed_s,
            "first_frame_s": self.first_frame_s,
            "fps": self.fps,
            "interrupted": self.interrupted,
            "warnings": self.warnings,
            "input_size_wh": list(self.input_size_wh) if self.input_size_wh is not None else None,
            "n_dropped": self.n_dropped,
            "selfcal": self.selfcal,
        }


def camera_for_frame(camera: Camera, width: int, height: int) -> tuple[Camera, str]:
    """The camera for frames of ``width x height``: itself, scaled (same aspect), or refused.

    Returns
    -------
    Camera
    str
        A warning when the camera was scaled, else ``""``.

    Raises
    ------
    CamrangeError
        When the aspect ratio differs by more than 1 % (a different camera or a crop).
    """
    if (width, height) == (camera.width, camera.height):
        return camera, ""
    if abs(width / height - camera.width / camera.height) > 0.01 * camera.width / camera.height:
        turned = abs(height / width - camera.width / camera.height) <= 0.01 * camera.width / camera.height
        why = (
            "the camera's image turned 90 degrees (a phone video played upright?): give a camera "
            "file for this orientation"
            if turned and width != height
            else "different aspect ratio: calibrate this camera or pass its own camera file"
        )
        raise CamrangeError(
            f"frame size {width}x{height} does not match the camera's {camera.width}x{camera.height} ({why})"
        )
    return camera.scaled(width, height), (
        f"frames are {width}x{height}, the camera file is {camera.width}x{camera.height}: "
        "scaled the intrinsics"
    )


def measure_frame(
    image: np.ndarray,
    camera: Camera,
    detector: Detector,
    options: MeasureOptions = MeasureOptions(),
    source_path: str | Path | None = None,
    calibrate: RunningSelfCal | None = None,
) -> tuple[Detections, DistanceResult]:
    """Detect objects in one BGR image and estimate their distances.

    Parameters
    ----------
    image : numpy.ndarray, shape (H, W, 3), uint8
        BGR image; its size must match *camera* (see :func:`camera_for_frame`).
    camera : Camera
    detector : Detector
        From :func:`camrange.detect.make_detector`.
    options : MeasureOptions
    source_path : str or Path, optional
        The file the image came from (label-file detectors need it).
    calibrate : RunningSelfCal, optional
        ``calibrate(camera, detections)`` returns the camera to measure with (the
        pose fitted to the boxes), and its ``upright_roll_deg`` the roll that turns
        the objects. By default ``options.selfcal`` fits this image alone.

    Returns
    -------
    Detections, DistanceResult
        Parallel: row ``i`` of the result is box ``i`` of the detections.
    """
    detections = detector(image, source_path)
    if options.classes:
        detections = detections.filter_classes(options.classes)
    if calibrate is None and options.selfcal != "none":
        calibrate = RunningSelfCal(options.selfcal, selfcal_roll=options.selfcal_roll)
    upright_roll_deg: float | None = camera.pose.roll_deg  # the file's turns objects; a fitted one may not
    if calibrate is not None:
        camera = calibrate(camera, detections)
        upright_roll_deg = calibrate.upright_roll_deg
    distances = estimate_distances(
        camera,
        detections.xyxy,
        list(detections.class_name),
        method=options.method,
        position_model=options.position_model,
        poi=options.poi,
        max_error_pct=options.max_error_pct,
        upright_roll_deg=upright_roll_deg,
    )
    return detections, distances


def _rows(
    detections: Detections,
    distances: DistanceResult,
    track_ids: np.ndarray | None,
    smoothed: Sequence[Any] | None,
    timed: bool = True,
) -> list[dict[str, Any]]:
    """One row per box; *timed*: the frames have times, so the tracks' speeds are said (else NaN)."""
    rows = []
    names = detections.class_name
    for i, base in enumerate(distances.rows()):
        row = {
            "track_id": int(track_ids[i]) if track_ids is not None and track_ids[i] > 0 else None,
            "class_name": names[i],
            "confidence": float(detections.confidence[i]),
            "xyxy": [float(v) for v in detections.xyxy[i]],
            **base,
        }
        if smoothed is not None:
            s = smoothed[i]
            row |= {
                "distance_smoothed_m": s.distance_m,
                "closing_speed_m_s": s.closing_speed_m_s if timed else math.nan,
                "time_to_contact_s": s.time_to_contact_s if timed else math.nan,
            }
        rows.append(row)
    return rows


VideoEncoder = Literal["auto", "pyav", "opencv"]

#: The longest fragment of an output video (s): what a killed run loses of it, at most (and x264's delay).
FRAGMENT_S = 1.0

#: PyAV's MP4 muxer options: fragments of at most FRAGMENT_S, each flushed to the file when complete.
#: Without ``flush_packets`` a fragment waited in the 256 KiB write buffer: cut mid-fragment, the
#: decoder stopped there (a killed 100-frame video played 87 frames of the 90 its fragments held).
FRAGMENTED_MP4 = {
    "movflags": "frag_keyframe+empty_moov+default_base_moof",
    "frag_duration": str(round(FRAGMENT_S * 1_000_000)),  # microseconds
    "flush_packets": "1",
}


class VideoOut:
    """A video file written frame by frame, opened at the first frame (its size).

    H.264 (``libx264``, ``yuv420p``) through PyAV when it is installed
    (``pip install 'camrange[video]'``): it plays in browsers, and each frame
    keeps its own time, so a variable-frame-rate input gives an output that
    plays at the input's pace. Without PyAV, OpenCV's MPEG-4 Part 2 (``mp4v``;
    desktop players, not browsers) at the nominal rate: this OpenCV build has
    no H.264 encoder.

    PyAV writes a fragmented MP4 (``movflags=frag_keyframe+empty_moov+default_base_moof``,
    as streaming servers do): the frames go to the file a fragment of at most
    :data:`FRAGMENT_S` at a time, each fragment flushed whole, so a process
    killed (``SIGKILL``) or a full disk leaves a file that plays up to the last
    fragment written: at most about a second is lost, not the whole video (an
    unfinished plain MP4 has no index, ``moov atom not found``). Fragments cut
    at that time or at x264's own keyframes; a frame's cost is unchanged (the
    keyframe interval is x264's). OpenCV's writer takes no container options
    (``OPENCV_FFMPEG_WRITER_OPTIONS`` goes to its encoder only, OpenCV 5.1):
    its MP4 plays only once :meth:`close` has written its index.

    Parameters
    ----------
    path : pathlib.Path
        The ``.mp4`` to write (its folder is created).
    fps : float
        Nominal frame rate (frames/s): OpenCV's rate, PyAV's stream rate.
    encoder : {"auto", "pyav", "opencv"}
        ``"auto"``: PyAV if importable, else OpenCV.
    """

    def __init__(self, path: Path, fps: float, encoder: VideoEncoder = "auto") -> None:
        if encoder not in ("auto", "pyav", "opencv"):
            raise ValueError(f"encoder must be auto, pyav or opencv, got {encoder!r}")
        if encoder == "auto":
            encoder = "pyav" if importlib.util.find_spec("av") is not None else "opencv"
        self.path, self.fps, self.encoder = path, float(fps) if fps > 0 else 30.0, encoder
        self._cv: cv2.VideoWriter | None = None
        self._av: Any = None
        self._stream: Any = None
        self._last_pts = -1
        self._failed = False  # a packet could not be written (a full disk): no more are tried

    def write(self, image: np.ndarray, time_s: float) -> None:
        """Append one BGR ``uint8`` frame (H, W, 3) shown at *time_s* (s since the first)."""
        if self.encoder == "opencv":
            if self._cv is None:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                h, w = image.shape[:2]
                self._cv = cv2.VideoWriter(str(self.path), cv2.VideoWriter.fourcc(*"mp4v"), self.fps, (w, h))
            self._cv.write(image)
            return
        import av

        h, w = image.shape[:2]
        if self._av is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._av = av.open(str(self.path), "w", options=FRAGMENTED_MP4)
            self._stream = self._av.add_stream("libx264", rate=Fraction(self.fps).limit_denominator(1001))
            # yuv420p needs even sides: an odd row or column is padded by repeating the last one
            self._stream.width, self._stream.height = w + w % 2, h + h % 2
            self._stream.pix_fmt = "yuv420p"
            # ultrafast: 2.7 ms per 640x480 frame alone, as OpenCV's mp4v (2.0-2.5; veryfast 7.2-7.5).
            # One thread: x264's own threads would encode during the inferences (measured: a
            # 640x480 video with --out, median of 15 runs, 43.3 ms per frame, 44.7 with x264's
            # threads, 40.2 with mp4v)
            self._stream.options = {"crf": "23", "preset": "ultrafast", "threads": "1"}
            self._stream.codec_context.time_base = Fraction(1, 1000)
        if w % 2 or h % 2:
            image = cv2.copyMakeBorder(image, 0, h % 2, 0, w % 2, cv2.BORDER_REPLICATE)
        frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(image), format="bgr24")
        pts = round(1000.0 * time_s) if math.isfinite(time_s) else self._last_pts + 1
        frame.pts = max(pts, self._last_pts + 1)  # strictly increasing, in ms
        frame.time_base = Fraction(1, 1000)
        self._last_pts = frame.pts
        try:
            for packet in self._stream.encode(frame):
                self._av.mux(packet)
        except BaseException:
            self._failed = True
            raise

    def close(self) -> None:
        """Finish the file (an unfinished MP4 does not play)."""
        if self._cv is not None:
            self._cv.release()
            self._cv = None
        if self._av is not None:
            container, self._av = self._av, None
            if self._failed:
                # After a failed write (ENOSPC) PyAV 18's next mux crashes the process
                # (SIGSEGV): nothing more is written, the file is closed and the write's error,
                # already raised, names it.
                with contextlib.suppress(OSError):
                    container.close()
                return
            for packet in self._stream.encode():
                container.mux(packet)
            container.close()


#: Frames decoded ahead of the one being measured (video files and folders).
READ_AHEAD = 2


def measure_source(
    source: FrameSource,
    camera: Camera,
    detector: Detector,
    writer: RowWriter | FanoutWriter | None = None,
    options: MeasureOptions = MeasureOptions(),
    out_dir: str | Path | None = None,
    on_frame: Callable[[FrameResult], None] | None = None,
) -> MeasureSummary:
    """Run the pipeline over every frame of *source*, writing as it goes.

    Parameters
    ----------
    source : FrameSource
        From :func:`~camrange.measure.sources.open_source`.
    camera : Camera
    detector : Detector
    writer : RowWriter, optional
        Receives each frame's object rows (flushed per frame).
    options : MeasureOptions
    out_dir : str or Path, optional
        Where annotated pictures go: ``annotated/`` and ``birdseye/`` PNGs per
        image, or ``annotated.mp4`` and ``birdseye.mp4`` for video and cameras.
    on_frame : callable, optional
        Called with each :class:`FrameResult` (progress bars, live display).

    Returns
    -------
    MeasureSummary
        Frames that could not be read or measured are listed in ``failures``;
        the run goes on past them. Ctrl-C ends the run cleanly with
        ``interrupted=True`` and everything written so far kept. A frame is
        counted (``n_frames``, ``n_objects``) when its rows are written, before
        its pictures: the frame in flight at Ctrl-C may be counted, and in the
        rows, without its annotated and bird's-eye pictures (or video frames).

    Raises
    ------
    CamrangeError
        When the frames of a video or camera do not fit the camera (another
        aspect ratio): every frame would fail alike, so the run stops at the first.
    """
    from camrange.viz.annotate import annotate
    from camrange.viz.birdseye import birdseye

    is_stream = source.kind in ("video", "camera")
    track = tracks(source, options)
    out = Path(out_dir) if out_dir is not None else None
    videos: dict[str, VideoOut] = {}
    if out is not None and is_stream:
        videos = {k: VideoOut(out / f"{k}.mp4", source.fps) for k in ("annotated", "birdseye")}
    size = getattr(detector, "input_size_wh", None)
    summary = MeasureSummary(input_size_wh=(int(size[0]), int(size[1])) if size is not None else None)
    trackers: dict[tuple[int, int], TrackedDistances] = {}
    cameras: dict[tuple[int, int], Camera] = {}
    selfcals: dict[tuple[int, int], RunningSelfCal] = {}  # per frame size, with --selfcal
    # per frame size: the bird's-eye view's field of view and effective range (the rows'
    # in_range limits), looked up once rather than for every frame
    views: dict[tuple[int, int], tuple[float, tuple[float, float]]] = {}
    # video files and folders are decoded ahead on the core that idles between
    # inferences; a live camera is read continuously instead, and its newest frame
    # measured: a frame that waited in a queue would be a stale one
    reader: ReadAhead[Frame] | LatestFrame[Frame] | None = None
    frames: Iterator[Frame] = source.frames()
    detect: Detector = detector
    if source.kind == "camera" and not options.every_frame:
        frames = reader = LatestFrame(frames, keep=lambda f: f.image is None)  # failures are reported
    elif source.kind in ("video", "folder"):
        ahead = ReadAhead(frames, depth=READ_AHEAD)
        frames = reader = ahead
        if isinstance(detector, GuardedDetector):  # checked once, not per frame
            guarded = detector

            def detect_paused(image_bgr: np.ndarray, source_path: str | Path | None = None) -> Detections:
                return guarded.detect(image_bgr, ahead.paused())  # no decoding beside the network

            detect = detect_paused
    start = time.perf_counter()
    try:
        for frame in frames:
            if frame.image is None:
                summary.failures.append((frame.source, frame.error))
                continue
            h, w = frame.image.shape[:2]
            if (w, h) not in cameras:
                try:
                    cameras[(w, h)], warning = camera_for_frame(camera, w, h)
                except CamrangeError as exc:
                    if is_stream:  # all its frames have this size: the camera file is wrong
                        raise CamrangeError(f"{source.name}: {exc}") from exc
                    summary.failures.append((frame.source, str(exc)))
                    continue
                if warning:
                    summary.warnings.append(warning)
            cam = cameras[(w, h)]
            calibrate = None
            if options.selfcal != "none":
                if (w, h) not in selfcals:
                    selfcals[(w, h)] = RunningSelfCal(
                        options.selfcal, options.selfcal_frames, options.selfcal_roll
                    )
                calibrate = selfcals[(w, h)]
            try:
                detections, distances = measure_frame(
                    frame.image, cam, detect, options, frame.source, calibrate=calibrate
                )
            except CamrangeError as exc:
                summary.failures.append((frame.source, str(exc)))
                continue
            # the camera this frame's distances used: the file's, or its fitted pose
            used = calibrate.camera if calibrate is not None and calibrate.camera is not None else cam
            track_ids = smoothed = None
            timed = True
            kept_rows: list[dict[str, Any]] = []
            if track:
                tracker = trackers.get((w, h))
                if tracker is None:  # one per frame size, built once (not a default built per frame)
                    tracker = trackers[(w, h)] = TrackedDistances(
                        cam.blind_area_m(), keep_frames=options.keep_frames
                    )
                if used is not cam:  # objects walking into the fitted pose's blind area are kept
                    tracker.keep_within_m = 1.5 * used.blind_area_m()
                # a folder without --fps has no times: the filter steps 1/30 s a frame, and the
                # speeds, in no unit (3 times too high for KITTI's 10 fps), are not said
                timed = math.isfinite(frame.time_s)
                time_s = frame.time_s if timed else frame.index / 30.0
                track_ids, smoothed, kept = tracker.update(
                    time_s, detections.xyxy, detections.class_id, distances.distance_m, distances.sigma_m
                )
                for k in kept:
                    name = (
                        detections.class_names[k.class_id]
                        if 0 <= k.class_id < len(detections.class_names)
                        else ""
                    )
                    kept_rows.append(
                        {
                            "track_id": k.track_id,
                            "class_name": name,
                            "status": "kept",
                            "distance_m": k.state.distance_m,
                            "sigma_m": k.state.sigma_m,
                            "distance_smoothed_m": k.state.distance_m,
                            "closing_speed_m_s": k.state.closing_speed_m_s if timed else math.nan,
                            "time_to_contact_s": k.state.time_to_contact_s if timed else math.nan,
                            "in_range": False,
                        }
                    )
            rows = _rows(detections, distances, track_ids, smoothed, timed) + kept_rows
            pose = used.pose  # the pose the distances used, in every row
            frame_info = {
                "frame": frame.index,
                "time_s": frame.time_s,
                "source": frame.source,
                "pitch_deg": pose.pitch_deg,
                "roll_deg": pose.roll_deg,
                "camera_height_m": pose.height_m,
            }
            if writer is not None:
                writer.write_frame(frame_info, rows)
            # counted with its rows: a frame interrupted in its pictures is in the totals as in the rows
            summary.n_frames += 1
            summary.n_objects += len(rows)
            summary.elapsed_s = summary.last_frame_s = time.perf_counter() - start
            if summary.n_frames == 1:
                summary.first_frame_s = summary.last_frame_s
            annotated = bird = None
            if out is not None:
                shown = smoothed_distances(distances, smoothed)
                annotated = annotate(
                    frame.image, detections.xyxy, list(detections.class_name), shown, distances.sigma_m
                )
                if (w, h) not in views:
                    ranges = camera_effective_range_m(cam, options.max_error_pct)  # as in_range
                    views[(w, h)] = (cam.field_of_view_deg()[0], ranges)
                hfov, view_range_m = views[(w, h)]
                if used is not cam:  # a fitted pose: its own range, as this frame's in_range used
                    view_range_m = camera_effective_range_m(used, options.max_error_pct)  # cached
                bird = birdseye(
                    distances.lateral_m,
                    distances.forward_m,
                    distances.sigma_m,
                    list(detections.class_name),
                    fov_deg=hfov,
                    effective_range_m=view_range_m,
                )
                if is_stream:
                    videos["annotated"].write(annotated, frame.time_s)
                    videos["birdseye"].write(bird, frame.time_s)
                else:
                    stem = Path(frame.source).stem
                    for sub, picture in (("annotated", annotated), ("birdseye", bird)):
                        (out / sub).mkdir(parents=True, exist_ok=True)
                        # whole or absent, a full disk said naming it
                        write_image(out / sub / f"{stem}.png", picture)
            if on_frame is not None:
                on_frame(FrameResult(frame, detections, distances, rows, annotated, bird))
    except KeyboardInterrupt:
        summary.interrupted = True
    finally:
        if reader is not None:
            reader.close()
            if isinstance(reader, LatestFrame):
                summary.n_dropped = reader.n_dropped
        if options.selfcal != "none":
            summary.selfcal = {
                "selfcal": options.selfcal,
                "selfcal_frames": options.selfcal_frames,
                "selfcal_roll": options.selfcal_roll,
            }
            summary.selfcal |= RunningSelfCal.summary_of(list(selfcals.values()))
        for video in videos.values():
            video.close()
        summary.elapsed_s = time.perf_counter() - start
    return summary


def smoothed_distances(distances: DistanceResult, smoothed: Sequence[Any] | None) -> np.ndarray:
    """Per-box distance to display: the track-smoothed one where a track has it."""
    if smoothed is None:
        return distances.distance_m
    values = np.array([s.distance_m for s in smoothed], dtype=np.float64)
    return np.where(np.isfinite(values), values, distances.distance_m)
