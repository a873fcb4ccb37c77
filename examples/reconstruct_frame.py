#!/usr/bin/python3
"""Reconstruct one real YCB-Video frame from Python and save / show it with Open3D.

    PYTHONPATH=build/python /usr/bin/python3 examples/reconstruct_frame.py \
        [--scene ../shared/data/ycbv/0001] [--frame 0] [--segmenter geometric|ground-truth|yolact] \
        [--out out/python-example] [--show] [--screenshot FILE.png]

Writes one coloured PLY per object (Open3D's writer) into --out and prints a table of the objects.
--show opens an Open3D window; --screenshot renders the clouds into a PNG (run it under xvfb-run
where there is no display).
"""

import argparse
import pathlib
import time

import numpy as np

import objrecon

REPO = pathlib.Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(REPO.parent / "shared" / "data" / "ycbv" / "0001"))
    ap.add_argument("--frame", type=int, default=0)
    ap.add_argument("--segmenter", default="geometric", choices=["geometric", "ground-truth", "yolact"])
    ap.add_argument("--model", default=str(REPO / "models" / "yolact-ycbv-r18l.yolact"), help="yolact model")
    ap.add_argument("--out", default="out/python-example")
    ap.add_argument("--show", action="store_true", help="open an Open3D window")
    ap.add_argument("--screenshot", help="render the clouds into this PNG")
    args = ap.parse_args()

    src = objrecon.open_source(args.scene)
    frame = src[args.frame]
    print(f"{src.description}, frame {frame.id}: color {frame.color.shape}, depth {frame.depth.dtype}")

    if args.segmenter == "yolact":
        segmenter = objrecon.YolactSegmenter(model=args.model, expected_classes=len(src.class_names) - 1)
    elif args.segmenter == "ground-truth":
        segmenter = objrecon.GroundTruthSegmenter(class_names=src.class_names)
    else:
        segmenter = objrecon.GeometricSegmenter(threads=2)

    t0 = time.perf_counter()
    result = objrecon.reconstruct(frame, segmenter=segmenter, threads=2)
    ms = 1000 * (time.perf_counter() - t0)
    print(f"reconstruct: {len(result.objects)} objects, {len(result)} points, {len(result.dropped)} dropped "
          f"in {ms:.1f} ms (segment {result.segment_ms:.1f}, vjtr {result.vjtr_ms:.1f}, bcc {result.bcc_ms:.1f})")
    print(f"{'id':>3} {'class':<22} {'points':>7} {'dropped':>7}  centroid (m)")
    for o in result.objects:
        c = o.points["xyz"].mean(axis=0)
        print(f"{o.id:>3} {o.class_name:<22} {len(o.points):>7} {len(o.dropped):>7}  "
              f"({c[0]:+.3f}, {c[1]:+.3f}, {c[2]:+.3f})")
    p = result.points  # structured view of the C++ buffer: xyz, rgb, u, v, instance, class_id
    assert np.shares_memory(p, result.points)

    import open3d as o3d  # Debian: python3-open3d

    clouds = objrecon.to_open3d(result)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for o, cloud in zip(result.objects, clouds):
        path = out / f"{frame.id}-{o.id}-{o.class_name or 'object'}.ply"
        o3d.io.write_point_cloud(str(path), cloud)
    print(f"wrote {len(clouds)} PLY files to {out}/")

    if args.screenshot or args.show:
        vis = o3d.visualization.Visualizer()
        vis.create_window("objrecon", width=960, height=720, visible=args.show)
        for cloud in clouds:
            vis.add_geometry(cloud)
        ctl = vis.get_view_control()  # look along the camera's +z, image up = -y
        ctl.set_front([0, 0, -1])
        ctl.set_up([0, -1, 0])
        ctl.set_lookat(p["xyz"].mean(axis=0).astype(float))
        ctl.set_zoom(0.7)
        vis.get_render_option().point_size = 2.5
        if args.show:
            vis.run()
        else:
            vis.poll_events()
            vis.update_renderer()
            vis.capture_screen_image(args.screenshot, do_render=True)
            print(f"wrote {args.screenshot}")
        vis.destroy_window()


if __name__ == "__main__":
    main()
