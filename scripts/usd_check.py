"""Checks a crowd USD export with Pixar's own reader (usd-core):

    python usd_check.py EXPORT.usda WORLD.json

1. USD's validators (UsdValidation, all that usd-core registers: stage metadata, UsdSkel
   binding, composition, attribute types, geometry...) report no errors.
2. UsdSkel: at every frame of WORLD.json (what `crowd export --world-json` wrote) and halfway
   between frames, each listed agent's joint world transforms, as
   UsdSkelSkeletonQuery.ComputeJointWorldTransforms computes them, match crowd's within
   1e-4 x (1 + |p|) (p: the joint's position). Halfway, crowd's are interpolated as USD
   interpolates the samples (lerp of translations, slerp of rotations).
Exits 1 if a check fails.
"""
import json
import sys

from pxr import Gf, Usd, UsdGeom, UsdSkel, UsdValidation

TOLERANCE = 1e-4


def matrices(rows16):
    """crowd's column-major 4x4 as a USD (row-vector) matrix: glam's columns are USD's rows."""
    return Gf.Matrix4d(*[float(v) for v in rows16])


def halfway(a, b, parents):
    """World matrices halfway between two frames' (lists of Gf.Matrix4d), as USD interpolates
    the local samples."""
    def local(frame, j):
        m = frame[j]
        return m if parents[j] < 0 else m * frame[parents[j]].GetInverse()
    out = []
    for j in range(len(a)):
        la, lb = Gf.Transform(local(a, j)), Gf.Transform(local(b, j))
        t = (la.GetTranslation() + lb.GetTranslation()) * 0.5
        r = Gf.Slerp(0.5, la.GetRotation().GetQuat(), lb.GetRotation().GetQuat())
        m = Gf.Matrix4d().SetScale(la.GetScale())
        m = m * Gf.Matrix4d().SetRotate(r) * Gf.Matrix4d().SetTranslate(t)
        out.append(m if parents[j] < 0 else m * out[parents[j]])
    return out


def worst(got, expected):
    w = 0.0
    for g, e in zip(got, expected):
        scale = 1.0 + e.ExtractTranslation().GetLength()
        for r in range(4):
            for c in range(4):
                w = max(w, abs(g[r][c] - e[r][c]) / scale)
    return w


def main():
    export_path, world_path = sys.argv[1:3]
    failed = False
    stage = Usd.Stage.Open(export_path)
    validators = UsdValidation.ValidationRegistry().GetOrLoadAllValidators()
    issues = UsdValidation.ValidationContext(validators).Validate(stage)
    errors = [i for i in issues if i.GetType() == UsdValidation.ValidationErrorType.Error]
    print(f"validators  {len(validators)} run: {len(errors)} errors, {len(issues) - len(errors)} other issues")
    for i in issues[:20]:
        print(f"            {i.GetErrorAsString()}")
    failed |= bool(errors)

    print(f"stage       upAxis {UsdGeom.GetStageUpAxis(stage)}, metersPerUnit "
          f"{UsdGeom.GetStageMetersPerUnit(stage)}, {stage.GetTimeCodesPerSecond()} time codes a second")
    world = json.load(open(world_path))
    cache = UsdSkel.Cache()
    queries = []
    for agent in world["agents"]:
        root = UsdSkel.Root(stage.GetPrimAtPath(f"/Crowd/Agents/Agent_{agent}"))
        cache.Populate(root, Usd.PrimDefaultPredicate)
        skeleton = UsdSkel.Skeleton(stage.GetPrimAtPath(f"/Crowd/Agents/Agent_{agent}/Skeleton"))
        queries.append(cache.GetSkelQuery(skeleton))
    topology = queries[0].GetTopology()
    parents = [topology.GetParent(j) for j in range(len(world["joints"]))]
    fps = stage.GetTimeCodesPerSecond()

    def compare(time_code, expected):
        xf = UsdGeom.XformCache(Usd.TimeCode(time_code))
        w = 0.0
        for query, joints in zip(queries, expected):
            got = query.ComputeJointWorldTransforms(xf)
            w = max(w, worst(got, joints))
        return w

    frames = [[[matrices(m) for m in agent] for agent in f["agents"]] for f in world["frames"]]
    on_frames = between = 0.0
    for f, frame in enumerate(frames):
        on_frames = max(on_frames, compare(f, frame))
        if f + 1 < len(frames):
            expected = [halfway(a, b, parents) for a, b in zip(frame, frames[f + 1])]
            between = max(between, compare(f + 0.5, expected))
    # Every vertex of each agent's body, skinned by UsdSkel, lies within reach of the joint
    # that moves it most.
    far = 0.0
    for agent in world["agents"]:
        root = UsdSkel.Root(stage.GetPrimAtPath(f"/Crowd/Agents/Agent_{agent}"))
        for binding in cache.ComputeSkelBindings(root, Usd.PrimDefaultPredicate):
            query = cache.GetSkelQuery(binding.GetSkeleton())
            for target in binding.GetSkinningTargets():
                time = Usd.TimeCode(len(frames) // 2)
                points = UsdGeom.Mesh(target.GetPrim()).GetPointsAttr().Get()
                if not target.ComputeSkinnedPoints(query.ComputeSkinningTransforms(time), points, time):
                    print(f"skinning    {target.GetPrim().GetPath()}: UsdSkel cannot skin it")
                    failed = True
                    continue
                per = target.GetNumInfluencesPerComponent()
                indices = target.GetJointIndicesPrimvar().Get()
                weights = target.GetJointWeightsPrimvar().Get()
                joints = [max(range(per), key=lambda k: weights[v * per + k]) for v in range(len(points))]
                joints = [indices[v * per + k] for v, k in enumerate(joints)]
                xf = UsdGeom.XformCache(time)
                # Skinned points are in the mesh's own space, under the SkelRoot's transform.
                to_world = xf.GetLocalToWorldTransform(target.GetPrim())
                world_xf = query.ComputeJointWorldTransforms(xf)
                for p, j in zip(points, joints):
                    at = to_world.Transform(Gf.Vec3d(p))
                    far = max(far, (at - world_xf[j].ExtractTranslation()).GetLength())
    print(f"skinning    every vertex within {far:.2f} m of the joint that moves it most")
    failed |= far > 1.0
    ok = lambda e: "ok" if e <= TOLERANCE else "FAILED"
    print(f"UsdSkel     {len(queries)} agents x {len(parents)} joints x {len(frames)} frames at "
          f"{fps} fps: worst {on_frames:.2e} x (1 + |p|) on frames ({ok(on_frames)}), "
          f"{between:.2e} halfway ({ok(between)})")
    failed |= on_frames > TOLERANCE or between > TOLERANCE
    sys.exit(1 if failed else 0)


main()
