# Default reproduction run: every figure and table at the sizes this machine runs in 30 minutes.
results: results
figures: paper_figures
work: work
gallery: [bunny, bunny10k, cow, bone, airplane, human, human-pose-1, human-pose-2, human-pose-3,
          human-pose-4, human-pose-5, sphere, torus, patch]
render:
  size: 400
solver: auto
# the Laplacian of every mesh of the run: cotan (the paper's) or intrinsic-delaunay (Sharp and Crane 2020)
laplacian: cotan
# kernel centres: a vertex facing the camera of each mesh's preferred view
centres: {cow: 231, bunny: 5867, bunny10k: 673, human: 10764, sphere: 0, patch: 840}
figure1: {mesh: cow, y: 2610, scales: [0.002, 0.01, 0.03, 0.1, 0.3, 1.0]}  # y: tip of the nose
figure2: {n: 2001, t: [0.1, 0.2]}
# your own meshes by path, usable by name in every mesh list below (figures, robustness, tables):
# meshes: {scan: {path: data/scan.ply, centre: 120}}
meshes: {}
figure4: {meshes: [cow, bunny10k, human], scales: [0.02, 0.1, 0.3, 1.0]}
limits: {meshes: [cow, bunny10k, human], scales: [1.0, 1.05], solver: clarabel}
solver_agreement:
  mesh: cow
  scales: [0.01, 0.05, 0.25]
  solvers: [clarabel, osqp, "cvxpy:CLARABEL", "cvxpy:OSQP", "cvxpy:SCS"]
support_growth: {mesh: cow, smallest: 0.005, largest: 0.5, steps: 30, eps: 0.01}
# --- robustness (rules/robustness.smk) ---
# kernels of mesh variants against the original's (Figure 5; C5, C6, C8); scales are t / t_max
robustness:
  noise: {mesh: cow, y: 231, scales: [0.01, 0.03, 0.1], sigmas: [0.05, 0.1, 0.2, 0.3, 0.5],
          directions: [normal, isotropic], seed: 0}
  tessellation: {mesh: bunny, y: 5867, scales: [0.005, 0.01], sizes: [20000, 14000, 10000, 6000, 3000],
                 seed: 0}
  deformation:
    scales: [0.01, 0.03, 0.1]
    poses: {mesh: human, y: 10764, poses: [1, 2, 3, 4, 5]}
    bend: {mesh: airplane, y: 1478, angle_deg: 45}
    controls: {mesh: cow, y: 231, seed: 0, factor: 3.0}
  partial:
    scales: [0.003, 0.01, 0.03, 0.1]
    submesh: {mesh: bunny10k, y: 673, around: 0.01}
    cuts:
      - {name: forearm, mesh: human, y: 10501, normal: [1, 0, 0], offset: 0.28, keep: positive}
      - {name: bunny, mesh: bunny10k, y: 673, normal: [0, 1, 0], offset: 13.0, keep: negative}
  figure5:
    - {experiment: noise, variant: normal-0.3, kind: biharmonic, scale: 0.03}
    - {experiment: tessellation, variant: "3000", kind: biharmonic, scale: 0.01}
    - {experiment: deformation, variant: pose-1, kind: biharmonic, scale: 0.03}
    - {experiment: partial, variant: forearm, kind: biharmonic, scale: 0.01, view: [5, -60]}
# --- applications (rules/applications.smk) ---
applications:
  seed: 0
  interpolation:
    sphere: 3                       # 642 vertices; the data is z
    anchors: [10, 40, 160]
    fixed_scale: 0.4
    figure: {mesh: cow, values: [1.0, -1.0, 1.0, -1.0, 0.5], sphere_anchors: 40}
  correspondence:
    human_edge: 0.0198              # isotropic remesh of the 13K human to about 3,000 vertices
    poses: [1, 2, 3, 4, 5]
    second: {mesh: cow, angle_deg: 20}
    landmarks: [2, 3, 5]
    n_scales: 20
    sample: 500
  separation: {shape: cow, points: 12, close: 0.05}
  figure9_pose: 1
# --- timing (rules/timing.smk) ---
# Table 1: one job per mesh (shape: target vertex counts; isotropically remeshed to each size, or
# the shape itself / its midpoint subdivision where within 1 %). Kernels at scales t/t_max, heat
# at t on unit area; calls over cap_seconds are recorded as "> cap". The whole-mesh QP (12-54 s
# per kernel at 28K) is timed at two scales here.
table1:
  series: [{shape: bunny, sizes: [2000, 4300, 8000, 16000]}, {shape: human, sizes: [8000, 13380]}]
  scales: [0.25, 0.0625, 0.015625, 0.00390625]
  whole_mesh_scales: [0.25, 0.00390625]
  heat_t: [0.25, 0.0625, 0.015625, 0.00390625]
  centres: 2
  slow_centres: 1
  repeats: 3
  repeat_below_seconds: 1.0
  cap_seconds: 20
  seed: 0
# Figure 6 (C12): heat support = where H >= heat_threshold max H; P_t, B_t matched in support area
figure6: {mesh: cow, y: 231, heat_t: [0.00390625, 0.015625, 0.0625], heat_threshold: 0.1,
          area_tolerance: 0.03, levels: [0.25, 0.5, 0.75], points_per_isoline: 100}
bench_solvers: false  # issue 4's benchmark on the 28K bunny (64 min here): paper config only
# --- hard meshes (rules/hard_meshes.smk) ---
# every method on meshes with slivers (msk.repro.hard_meshes.CORPUS); centres: vertex ids or
# "stiffest" (the largest (W^-1 L)_ii); whole-mesh solvers only up to whole_mesh_max_vertices; a
# call over cap_seconds is recorded "over cap" (and stops that whole-mesh solver for that kind)
hard_meshes:
  meshes: [sphere3-needle-1e-6, sphere3-needle-1e-9, sphere3-cap, sphere3-tiny-area, cow-needles-1e-8,
           cow-cap, cow-tiny-area, cow-cut, bunny10k]
  centres: [stiffest]
  scales: [0.015625, 0.0625, 0.25]
  solvers: [auto, clarabel, clarabel-faer, osqp, "cvxpy:CLARABEL", "cvxpy:OSQP", "cvxpy:SCS", "cvxpy:MOSEK"]
  whole_mesh_max_vertices: 1000
  heat_t: 0.01
  # expm's cost grows with t ||W^-1 L||_1: where it ran (results/paper/hard_meshes.csv at 1666cc9)
  # that was 9e4 to 2.4e5 (9 to 16 s); on the eight meshes over 60 s, 4.6e6 and more
  expm_max_norm: 1.0e+6
  anchors: 4
  n_scales: 4
  cap_seconds: 10
# --- graphs (rules/graphs.smk; issue 19, the kernels on graphs) ---
# semi-supervised classification of scikit-learn's 8x8 digits on their kNN graph (msk.Graph.knn):
# RBF interpolation of the one-hot labels with P_t (and B_t) at t = Area/m (m labelled nodes) and at
# t = fixed_scale Area (the budget of Area/m at the largest m, 200), the heat kernel at the time
# matched to P_t's support, against scikit-learn's LabelSpreading (kNN, same k) and 1-NN in feature
# space. B_t at t = Area/m costs about 80 s a seed here (its supports span most of the graph), so
# this config takes 5 seeds; B_t at the fixed budget is left to the paper config.
graphs:
  points: null                     # all 1797 digits
  neighbours: 10
  masses: degree
  labels_per_class: [1, 2, 5, 10, 20]
  seeds: 5
  scaled_kinds: [prebiharmonic, biharmonic]
  fixed_kinds: [prebiharmonic]
  fixed_scale: 0.005
  heat: true
  heat_probes: 5
  profile_centre: 0
# --- point clouds (rules/point_clouds.smk; issue 19) ---
# clouds of each mesh (its vertices, points sampled on it) against its kernels; scales t / t_max on
# each domain (budgets "scale"), and on the bunny10k also at the mesh's t ("mesh t": its cloud
# closes the mesh's five holes, so its t_max of B_t is another); heat at t on the unit-area domain.
# The 32K clouds are left out (130 s per cloud at one centre); the run takes about 4 minutes.
point_clouds:
  n_neighbors: 30
  seed: 0
  scales: [0.015625, 0.0625, 0.25]
  heat_t: [0.002, 0.008]
  meshes:
    - {mesh: bunny10k, centres: [673], vertices: true, densities: [2000, 4000, 8000, 16000],
       budgets: [scale, mesh t]}
    - {mesh: human, centres: [10764], vertices: true, densities: [2000, 4000, 8000, 16000],
       budgets: [scale]}
  figure_scale: 0.0625
  figure_points: [2000, 16000]
  noise: {mesh: human, centre: 10764, points: 8000, sigmas: [0.1, 0.25, 0.5]}
  partial:
    points: 16000
    scales: [0.00390625, 0.015625, 0.0625, 0.25]
    near_cut: 3.0
    cuts:
      - {name: bunny, mesh: bunny10k, centre: 673, normal: [0, 1, 0], offset: 13.0, keep: negative}
