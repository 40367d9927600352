# Every rule at small sizes, in minutes, into a scratch folder (CI).
results: work/smoke/results
figures: work/smoke/paper_figures
work: work/smoke
gallery: [cow, human-pose-1, patch]
render:
  size: 160
solver: auto
# CI: fail if a claim's verdict is worse than in the committed report of the last default run;
# except C11 (time against mesh size), which meshes of 1K to 4.3K under a CI load cannot settle: the
# smoke run measured a slope of 1.66 there where the default run measures 1.47 from 2K to 16K
verdicts_baseline: results/claims.csv
verdicts_unchecked: [C11]
centres: {cow: 1500, patch: 840, human-pose-1: 5000}
figure1: {mesh: patch, y: 840, scales: [0.05, 1.0]}
figure2: {n: 2001, t: [0.1, 0.2]}  # C10 needs the fine path (401 nodes: 6e-3 stretching error)
# a mesh of your own, by path: here the cow written to a file by rule export_mesh, read back as a file
meshes: {own-cow: {path: work/smoke/exported/cow.ply, centre: 1500}}
figure4: {meshes: [patch, own-cow], scales: [0.1]}
limits: {meshes: [patch], scales: [1.0, 1.05], solver: clarabel}
solver_agreement: {mesh: patch, scales: [0.05], solvers: [clarabel, osqp]}
support_growth: {mesh: patch, smallest: 0.01, largest: 0.1, steps: 4}
# --- robustness (rules/robustness.smk) ---
# all on the cow at vertex 231; the noise rows are default-config rows (same mesh, centre, scale,
# seed), so C8 reads alike
robustness:
  noise: {mesh: cow, y: 231, scales: [0.1], sigmas: [0.5], directions: [isotropic], seed: 0}
  tessellation: {mesh: cow, y: 231, scales: [0.1], sizes: [1000], seed: 0}
  deformation:
    scales: [0.1]
    poses: {mesh: human, y: 10764, poses: []}
    bend: {mesh: cow, y: 231, angle_deg: 30}
    controls: {mesh: cow, y: 231, seed: 0, factor: 3.0}
  partial:
    scales: [0.03, 0.1]
    submesh: {mesh: cow, y: 231, around: 0.03}
    cuts:
      - {name: cow, mesh: cow, y: 231, normal: [0, 0, 1], offset: 0.569, keep: negative}
  figure5:
    - {experiment: noise, variant: isotropic-0.5, kind: biharmonic, scale: 0.1}
    - {experiment: tessellation, variant: "1000", kind: biharmonic, scale: 0.1}
    - {experiment: deformation, variant: bent, kind: biharmonic, scale: 0.1}
    - {experiment: partial, variant: cow, kind: prebiharmonic, scale: 0.03}
# --- applications (rules/applications.smk) ---
applications:
  seed: 0
  interpolation:
    sphere: 2
    anchors: [8, 32]
    fixed_scale: 0.4
    figure: {mesh: bone, values: [1.0, -1.0, 1.0], sphere_anchors: 32}
  correspondence:
    human_edge: 0.0198
    poses: []                       # the human (3,000 vertices at least) is too slow here
    second: {mesh: bone, angle_deg: 20}
    landmarks: [2, 3]
    n_scales: 6
    sample: 100
  separation: {shape: bone, points: 8, close: 0.05}
  figure9_pose: 1
# --- timing (rules/timing.smk) ---
table1:
  series: [{shape: bunny, sizes: [1000, 2000, 4300]}, {shape: cow, sizes: [1600]}]
  scales: [0.25, 0.00390625]
  whole_mesh_scales: [0.25]
  heat_t: [0.25, 0.00390625]
  centres: 2
  slow_centres: 1
  repeats: 1
  repeat_below_seconds: 1.0
  cap_seconds: 4
  seed: 0
figure6: {mesh: cow, y: 231, heat_t: [0.015625, 0.0625], heat_threshold: 0.1,
          area_tolerance: 0.03, levels: [0.25, 0.5, 0.75], points_per_isoline: 60}
bench_solvers: false
# --- hard meshes (rules/hard_meshes.smk): two meshes, two scales, three solvers; under a minute ---
hard_meshes:
  meshes: [sphere3-needle-1e-9, cow-needles-1e-8]
  centres: [stiffest]
  scales: [0.015625, 0.25]
  solvers: [auto, clarabel, "cvxpy:CLARABEL"]
  whole_mesh_max_vertices: 1000
  heat_t: 0.01
  expm_max_norm: 1.0e+6
  anchors: 4
  n_scales: 3
  cap_seconds: 5
# --- graphs (rules/graphs.smk): the first 600 digits, two label counts, two seeds ---
graphs:
  points: 600
  neighbours: 10
  masses: degree
  labels_per_class: [1, 5]
  seeds: 2
  scaled_kinds: [prebiharmonic, biharmonic]
  fixed_kinds: [prebiharmonic, biharmonic]
  fixed_scale: 0.02
  heat: true
  heat_probes: 5
  profile_centre: 0
# --- point clouds (rules/point_clouds.smk): the cow (one repeated vertex), two densities ---
point_clouds:
  n_neighbors: 30
  seed: 0
  scales: [0.015625, 0.0625, 0.25]
  heat_t: [0.008]
  meshes:
    - {mesh: cow, centres: [231], vertices: true, densities: [1000, 3000], budgets: [scale]}
  figure_scale: 0.0625
  figure_points: [1000, 3000]
  noise: {mesh: cow, centre: 231, points: 2000, sigmas: [0.25]}
  partial:
    points: 3000
    scales: [0.00390625, 0.25]
    near_cut: 3.0
    cuts:
      - {name: cow, mesh: cow, centre: 231, normal: [0, 0, 1], offset: 0.569, keep: negative}
