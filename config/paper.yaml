# Paper-scale run (make paper): the kernel figures as in config.yaml; Table 1 up to 53K vertices and the
# human at 53K, the 50K-to-5K decimation sweep, and issue 4's solver benchmark on the 28K bunny. Its
# outputs go to results/paper/ and paper_figures/paper/ (its own provenance and report), beside the
# default run's. The correspondence runs on the full 13K human and its five poses (config.yaml remeshes
# them to about 3,000 vertices).
results: results/paper
figures: paper_figures/paper
work: work/paper
gallery: [bunny, bunny10k, cow, bone, airplane, human, human-pose-1, human-pose-2, human-pose-3,
          human-pose-4, human-pose-5, sphere, torus, patch]
render:
  size: 400
solver: auto
# kernel centres: a vertex facing the camera of each mesh's preferred view
centres: {cow: 231, bunny: 5867, bunny10k: 673, human: 10764, sphere: 0, patch: 840}
figure1: {mesh: cow, y: 2610, scales: [0.002, 0.01, 0.03, 0.1, 0.3, 1.0]}  # y: tip of the nose
figure2: {n: 2001, t: [0.1, 0.2]}
figure4: {meshes: [cow, bunny10k, human], scales: [0.02, 0.1, 0.3, 1.0]}
limits: {meshes: [cow, bunny10k, human], scales: [1.0, 1.05], solver: clarabel}
solver_agreement:
  mesh: cow
  scales: [0.01, 0.05, 0.25]
  solvers: [clarabel, osqp, "cvxpy:CLARABEL", "cvxpy:OSQP", "cvxpy:SCS"]
support_growth: {mesh: cow, smallest: 0.005, largest: 0.5, steps: 30, eps: 0.01}
# --- robustness (rules/robustness.smk) ---
# kernels of mesh variants against the original's (Figure 5; C5, C6, C8); scales are t / t_max.
# Tessellation as in the paper: a 50K bunny (the 28K bunny subdivided, then decimated) down to 5K.
robustness:
  noise: {mesh: bunny10k, y: 673, scales: [0.01, 0.03, 0.1], sigmas: [0.05, 0.1, 0.2, 0.3, 0.4, 0.5],
          directions: [normal, isotropic], seed: 0}
  tessellation: {mesh: bunny-sub50000, y: 5867, scales: [0.005, 0.02],
                 sizes: [40000, 28000, 20000, 14000, 10000, 7000, 5000], seed: 0}
  deformation:
    scales: [0.01, 0.03, 0.1, 0.2]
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
    - {experiment: noise, variant: normal-0.4, kind: biharmonic, scale: 0.03}
    - {experiment: tessellation, variant: "5000", kind: biharmonic, scale: 0.02}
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
    human_edge: null                # the full 13K human and poses
    poses: [1, 2, 3, 4, 5]
    second: {mesh: cow, angle_deg: 20}
    landmarks: [2, 3, 5]
    n_scales: 20
    sample: 500
  separation: {shape: cow, points: 12, close: 0.05}
  figure9_pose: 1
# --- timing (rules/timing.smk) ---
# Table 1 at the paper's sizes (2K ... 53K; the second shape at the two largest), every scale
table1:
  series: [{shape: bunny, sizes: [2000, 4300, 8000, 16000, 28088, 53000]},
           {shape: human, sizes: [13380, 53514]}]
  scales: [0.25, 0.0625, 0.015625, 0.00390625]
  whole_mesh_scales: [0.25, 0.0625, 0.015625, 0.00390625]
  heat_t: [0.25, 0.0625, 0.015625, 0.00390625]
  centres: 5
  slow_centres: 1
  repeats: 3
  repeat_below_seconds: 1.0
  cap_seconds: 60
  seed: 0
figure6: {mesh: human, y: 10764, heat_t: [0.00390625, 0.015625, 0.0625], heat_threshold: 0.1,
          area_tolerance: 0.03, levels: [0.25, 0.5, 0.75], points_per_isoline: 100}
bench_solvers: true
# --- hard meshes (rules/hard_meshes.smk): the default corpus, the decimated bunny and the 53.5K
# subdivided human; whole-mesh solvers up to the cow's size ---
hard_meshes:
  meshes: [sphere3-needle-1e-6, sphere3-needle-1e-9, sphere3-cap, sphere3-tiny-area, cow-needles-1e-8,
           cow-cap, cow-tiny-area, cow-cut, bunny10k, bunny-decimated5000, human-subdivided50000]
  centres: [stiffest]
  scales: [0.015625, 0.0625, 0.25]
  solvers: [auto, clarabel, clarabel-faer, osqp, "cvxpy:CLARABEL", "cvxpy:OSQP", "cvxpy:SCS", "cvxpy:MOSEK"]
  whole_mesh_max_vertices: 3000
  heat_t: 0.01
  # expm's cost grows with t ||W^-1 L||_1: where it ran (results/paper/hard_meshes.csv at 1666cc9)
  # that was 9e4 to 2.4e5 (9 to 16 s); on the eight meshes over 60 s, 4.6e6 and more
  expm_max_norm: 1.0e+6
  anchors: 4
  n_scales: 6
  cap_seconds: 60
# --- graphs (rules/graphs.smk): as config.yaml, with B_t at both budgets too (about 100 s a seed,
# estimated from one seed of the default sizes: some 17 minutes) ---
graphs:
  points: null
  neighbours: 10
  masses: degree
  labels_per_class: [1, 2, 5, 10, 20]
  seeds: 10
  scaled_kinds: [prebiharmonic, biharmonic]
  fixed_kinds: [prebiharmonic, biharmonic]
  fixed_scale: 0.005
  heat: true
  heat_probes: 5
  profile_centre: 0
# --- point clouds (rules/point_clouds.smk): as config.yaml, with the 32K clouds ---
point_clouds:
  n_neighbors: 30
  seed: 0
  scales: [0.015625, 0.0625, 0.25]
  heat_t: [0.002, 0.008]
  meshes:
    - {mesh: bunny10k, centres: [673], vertices: true, densities: [2000, 4000, 8000, 16000, 32000],
       budgets: [scale, mesh t]}
    - {mesh: human, centres: [10764], vertices: true, densities: [2000, 4000, 8000, 16000, 32000],
       budgets: [scale]}
  figure_scale: 0.0625
  figure_points: [2000, 32000]
  noise: {mesh: human, centre: 10764, points: 16000, sigmas: [0.1, 0.25, 0.5]}
  partial:
    points: 32000
    scales: [0.00390625, 0.015625, 0.0625, 0.25]
    near_cut: 3.0
    cuts:
      - {name: bunny, mesh: bunny10k, centre: 673, normal: [0, 1, 0], offset: 13.0, keep: negative}
      - {name: forearm, mesh: human, centre: 10501, normal: [1, 0, 0], offset: 0.28, keep: positive}
