$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the msk reproduction workflow (defaults filled in by the schema).
type: object
properties:
  results:
    type: string
    default: results
    description: folder of tables and the report (committed after a full default run)
  figures:
    type: string
    default: paper_figures
    description: folder of figures (committed after a full default run)
  work:
    type: string
    default: work
    description: folder of intermediate results (meshes, kernels); not committed
  gallery:
    type: array
    items: {type: string}
    minItems: 1
    description: data set names drawn in the gallery of meshes
  render:
    type: object
    properties:
      size: {type: integer, minimum: 64, maximum: 4000, default: 400}
    default: {}
  verdicts_baseline:
    type: string
    description: a committed claims.csv; the run fails if any claim's verdict is worse (CI, smoke)
  verdicts_unchecked:
    type: array
    items: {type: string, pattern: "^C[0-9]+$"}
    default: []
    description: claims left out of the verdict check (timing claims, which a small run on a shared
      machine cannot settle)
  solver:
    type: string
    default: auto
    description: solver for every kernel of the workflow (see msk.qp.SOLVERS)
  laplacian:
    type: string
    enum: [cotan, intrinsic-delaunay]
    default: cotan
    description: the Laplacian (and vertex areas) of every mesh of the run (see msk.Mesh); cotan is
      the paper's, intrinsic-delaunay is robust-laplacian's (Sharp and Crane 2020)
  centres:
    type: object
    additionalProperties: {type: integer, minimum: 0}
    description: the kernel centre y (vertex index) used for each mesh
  meshes:
    type: object
    description: your own meshes by path, each usable by name in every mesh list of the config
    additionalProperties:
      type: object
      properties:
        path: {type: string, description: "a mesh file: .obj, .ply, .off or .stl"}
        centre: {type: integer, minimum: 0, description: "its kernel centre y (vertex index)"}
      required: [path, centre]
      additionalProperties: false
  figure1:
    type: object
    properties:
      mesh: {type: string}
      y: {type: integer, minimum: 0}
      scales: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
    required: [mesh, y, scales]
  figure2:
    type: object
    properties:
      n: {type: integer, minimum: 101}
      t: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2}
    required: [n, t]
  figure4:
    type: object
    properties:
      meshes: {type: array, items: {type: string}, minItems: 1}
      scales: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
    required: [meshes, scales]
  limits:
    type: object
    properties:
      meshes: {type: array, items: {type: string}, minItems: 1}
      scales: {type: array, items: {type: number, minimum: 1}, minItems: 1}
      solver: {type: string}
    required: [meshes, scales, solver]
  solver_agreement:
    type: object
    properties:
      mesh: {type: string}
      scales: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      solvers: {type: array, items: {type: string}, minItems: 1}
    required: [mesh, scales, solvers]
  support_growth:
    type: object
    properties:
      mesh: {type: string}
      smallest: {type: number, exclusiveMinimum: 0}
      largest: {type: number, exclusiveMinimum: 0, maximum: 1}
      steps: {type: integer, minimum: 2}
      eps: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 0.01}
    required: [mesh, smallest, largest, steps]
  # --- robustness (rules/robustness.smk) ---
  robustness:
    type: object
    description: kernels of mesh variants against the original's (rules/robustness.smk); scales t / t_max
    properties:
      noise:
        type: object
        properties:
          mesh: {type: string}
          y: {type: integer, minimum: 0}
          scales: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1}, minItems: 1}
          sigmas: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1,
                   description: noise standard deviation as a fraction of the mean edge length}
          directions: {type: array, items: {enum: [normal, isotropic]}, minItems: 1}
          seed: {type: integer}
        required: [mesh, y, scales, sigmas, directions, seed]
        additionalProperties: false
      tessellation:
        type: object
        properties:
          mesh: {type: string, description: "a data set, or <data set>-sub<n>: subdivided, then decimated to n"}
          y: {type: integer, minimum: 0}
          scales: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1}, minItems: 1}
          sizes: {type: array, items: {type: integer, minimum: 100}, minItems: 1,
                  description: vertex counts of the decimations}
          seed: {type: integer}
        required: [mesh, y, scales, sizes, seed]
        additionalProperties: false
      deformation:
        type: object
        properties:
          scales: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1}, minItems: 1}
          poses:
            type: object
            properties:
              mesh: {const: human}
              y: {type: integer, minimum: 0}
              poses: {type: array, items: {type: integer, minimum: 1}}
            required: [mesh, y, poses]
          bend:
            type: object
            properties:
              mesh: {type: string}
              y: {type: integer, minimum: 0}
              angle_deg: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 360}
            required: [mesh, y, angle_deg]
          controls:
            type: object
            properties:
              mesh: {type: string}
              y: {type: integer, minimum: 0}
              seed: {type: integer}
              factor: {type: number, exclusiveMinimum: 0}
            required: [mesh, y, seed, factor]
        required: [scales, poses, bend, controls]
        additionalProperties: false
      partial:
        type: object
        properties:
          scales: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1}, minItems: 1}
          submesh:
            type: object
            properties:
              mesh: {type: string}
              y: {type: integer, minimum: 0}
              around: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1,
                       description: the part is the faces around the supports at this scale (2 rings)}
            required: [mesh, y, around]
          cuts:
            type: array
            description: remeshed plane cuts (a list, so that a config file replaces it whole)
            items:
              type: object
              properties:
                name: {type: string, pattern: "^[A-Za-z0-9.-]+$"}
                mesh: {type: string}
                y: {type: integer, minimum: 0}
                normal: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
                offset: {type: number}
                keep: {enum: [positive, negative]}
              required: [name, mesh, y, normal, offset, keep]
        required: [scales, submesh, cuts]
        additionalProperties: false
      figure5:
        type: array
        minItems: 1
        items:
          type: object
          properties:
            experiment: {enum: [noise, tessellation, deformation, partial]}
            variant: {type: string}
            kind: {enum: [prebiharmonic, biharmonic]}
            scale: {type: number, exclusiveMinimum: 0}
            view: {type: array, items: {type: number}, minItems: 2, maxItems: 2,
                   description: "(elevation, azimuth) in degrees; default the data set's view"}
          required: [experiment, variant, kind, scale]
    required: [noise, tessellation, deformation, partial, figure5]
    additionalProperties: false
  # --- applications (rules/applications.smk) ---
  applications:
    type: object
    description: Section 7, RBF interpolation (C13, Figure 7) and correspondence (C14, Figures 8, 9)
    properties:
      seed: {type: integer, minimum: 0, description: seed of every farthest point sampling}
      interpolation:
        type: object
        properties:
          sphere: {type: integer, minimum: 1, maximum: 6, description: msk.sphere subdivisions}
          anchors: {type: array, items: {type: integer, minimum: 1}, minItems: 2}
          fixed_scale: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
          figure:
            type: object
            properties:
              mesh: {type: string}
              values: {type: array, items: {type: number}, minItems: 2}
              sphere_anchors: {type: integer, minimum: 1}
            required: [mesh, values, sphere_anchors]
        required: [sphere, anchors, fixed_scale, figure]
      correspondence:
        type: object
        properties:
          human_edge:
            type: [number, "null"]
            exclusiveMinimum: 0
            description: remesh the human to this edge length (units of sqrt(area)); null keeps it
          poses:
            type: array
            items: {type: integer, minimum: 1, maximum: 5}
            description: human poses paired with the rest pose; [] leaves the human out
          second:
            type: object
            properties:
              mesh: {type: string}
              angle_deg: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 180}
            required: [mesh, angle_deg]
          landmarks: {type: array, items: {type: integer, minimum: 1}, minItems: 1}
          n_scales: {type: integer, minimum: 2}
          sample: {type: integer, minimum: 10, description: vertices evaluated per map}
        required: [human_edge, poses, second, landmarks, n_scales, sample]
      separation:
        type: object
        properties:
          shape: {type: string}
          points: {type: integer, minimum: 2}
          close: {type: number, exclusiveMinimum: 0}
        required: [shape, points, close]
      figure9_pose: {type: integer, minimum: 1, maximum: 5}
    required: [seed, interpolation, correspondence, separation, figure9_pose]
  # --- timing (rules/timing.smk) ---
  table1:
    type: object
    description: Table 1 timings (rules/timing.smk)
    properties:
      series:
        type: array
        minItems: 1
        description: per shape (a data set name), the target vertex counts; the first gives the slopes
        items:
          type: object
          properties:
            shape: {type: string}
            sizes: {type: array, items: {type: integer, minimum: 100}, minItems: 1}
          required: [shape, sizes]
          additionalProperties: false
      scales: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}, minItems: 1}
      whole_mesh_scales: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}}
      heat_t: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      centres: {type: integer, minimum: 1}
      slow_centres: {type: integer, minimum: 1}
      repeats: {type: integer, minimum: 1}
      repeat_below_seconds: {type: number, minimum: 0}
      cap_seconds: {type: number, exclusiveMinimum: 0}
      seed: {type: integer, minimum: 0}
    required: [series, scales, whole_mesh_scales, heat_t, centres, slow_centres, repeats,
               repeat_below_seconds, cap_seconds, seed]
  figure6:
    type: object
    description: heat kernel against support-matched P_t and B_t (C12)
    properties:
      mesh: {type: string}
      y: {type: integer, minimum: 0}
      heat_t: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      heat_threshold: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      area_tolerance: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      levels: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}, minItems: 1}
      points_per_isoline: {type: integer, minimum: 3}
    required: [mesh, y, heat_t, heat_threshold, area_tolerance, levels, points_per_isoline]
  # --- hard meshes (rules/hard_meshes.smk) ---
  hard_meshes:
    type: object
    description: every method of msk on meshes with slivers (msk.repro.hard_meshes), one row per call
    properties:
      meshes:
        type: array
        items: {type: string}
        minItems: 1
        description: names of msk.repro.hard_meshes.CORPUS
      centres:
        type: array
        items:
          oneOf: [{type: integer, minimum: 0}, {const: stiffest}]
        minItems: 1
        description: kernel centres on every mesh, vertex ids or "stiffest" (the largest (W^-1 L)_ii)
      scales: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}, minItems: 1}
      solvers:
        type: array
        items: {type: string}
        minItems: 1
        description: auto and names of msk.qp.SOLVERS; one not usable here is recorded as skipped
      whole_mesh_max_vertices: {type: integer, minimum: 1,
                                description: every solver but auto is skipped on larger meshes}
      heat_t: {type: number, exclusiveMinimum: 0, description: heat time on the unit-area mesh}
      expm_max_norm: {type: number, exclusiveMinimum: 0,
                      description: "the heat kernel by expm is skipped where t ||W^-1 L||_1 is above it"}
      anchors: {type: integer, minimum: 2, description: interpolation anchors (P_t at scale 1/anchors)}
      n_scales: {type: integer, minimum: 2, description: B_t descriptor scales of the correspondence}
      cap_seconds: {type: number, exclusiveMinimum: 0, description: per call}
    required: [meshes, centres, scales, solvers, whole_mesh_max_vertices, heat_t, expm_max_norm,
               anchors, n_scales, cap_seconds]
    additionalProperties: false
  # --- graphs (rules/graphs.smk) ---
  graphs:
    type: object
    description: semi-supervised classification of the digits on their kNN graph (msk.repro.graphs)
    properties:
      points:
        oneOf: [{type: "null"}, {type: integer, minimum: 100}]
        description: the first points of scikit-learn's digits (null for all 1797)
      neighbours: {type: integer, minimum: 1, description: k of the kNN graph and of LabelSpreading}
      masses: {type: string, enum: [degree, uniform], description: node masses of msk.Graph}
      labels_per_class:
        type: array
        items: {type: integer, minimum: 1}
        minItems: 1
        description: labelled points per class (nested sets per seed)
      seeds: {type: integer, minimum: 1, description: seeds 0..seeds-1 of the labelled sets}
      scaled_kinds:
        type: array
        items: {type: string, enum: [prebiharmonic, biharmonic]}
        description: kernels at t = Area/m (m labelled nodes)
      fixed_kinds:
        type: array
        items: {type: string, enum: [prebiharmonic, biharmonic]}
        description: kernels at t = fixed_scale Area
      fixed_scale: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      heat: {type: boolean, description: the heat kernel at the time matched to P_t's support}
      heat_probes: {type: integer, minimum: 1, description: labelled nodes whose columns choose the heat time}
      profile_centre: {type: integer, minimum: 0, description: node of the figure's kernel-per-class panel}
    required: [points, neighbours, masses, labels_per_class, seeds, scaled_kinds, fixed_kinds,
               fixed_scale, heat, heat_probes, profile_centre]
    additionalProperties: false
  bench_solvers:
    type: boolean
    description: run issue 4's solver benchmark (benchmarks/bench_solvers.py) into results/
  # --- point clouds (rules/point_clouds.smk) ---
  point_clouds:
    type: object
    description: kernels on point clouds of meshes against the meshes' kernels (msk.repro.point_clouds)
    properties:
      n_neighbors: {type: integer, minimum: 3, description: robust-laplacian's points per local triangulation}
      seed: {type: integer, minimum: 0, description: of the sampled points and the noise}
      scales: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}, minItems: 1,
               description: "t / t_max of P_t and B_t"}
      heat_t: {type: array, items: {type: number, exclusiveMinimum: 0}, description: heat times (unit area)}
      meshes:
        type: array
        minItems: 1
        items:
          type: object
          properties:
            mesh: {type: string, description: a name of msk.load_mesh}
            centres: {type: array, items: {type: integer, minimum: 0}, minItems: 1,
                      description: mesh vertices; a cloud's centre is its point nearest each}
            vertices: {type: boolean, description: the mesh's vertices as one of the clouds}
            densities: {type: array, items: {type: integer, minimum: 100}, description: sampled points}
            budgets:
              type: array
              items: {enum: [scale, mesh t]}
              minItems: 1
              description: "the cloud's t: t / t_max of the cloud (scale) or the mesh kernel's t (mesh t)"
          required: [mesh, centres, vertices, densities, budgets]
          additionalProperties: false
      figure_scale: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1,
                     description: "the figure's t / t_max, one of scales"}
      figure_points:
        type: array
        items:
          oneOf: [{type: integer, minimum: 1}, {const: vertices}]
        description: the clouds drawn (sizes of densities, or vertices), on the first mesh
      noise:
        type: object
        properties:
          mesh: {type: string}
          centre: {type: integer, minimum: 0}
          points: {type: integer, minimum: 100}
          sigmas: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1,
                   description: fractions of the clean cloud's mean nearest-neighbour spacing}
        required: [mesh, centre, points, sigmas]
        additionalProperties: false
      partial:
        type: object
        properties:
          points: {type: integer, minimum: 100, description: the whole sampled cloud}
          scales: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1},
                   minItems: 1, description: "t / t_max of the whole cloud (the part takes its t)"}
          near_cut: {type: number, minimum: 0, description: mean spacings from the plane left out of error_rms_far}
          cuts:
            type: array
            minItems: 1
            items:
              type: object
              properties:
                name: {type: string}
                mesh: {type: string}
                centre: {type: integer, minimum: 0}
                normal: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
                offset: {type: number}
                keep: {enum: [positive, negative]}
              required: [name, mesh, centre, normal, offset, keep]
              additionalProperties: false
        required: [points, scales, near_cut, cuts]
        additionalProperties: false
    required: [n_neighbors, seed, scales, heat_t, meshes, figure_scale, figure_points, noise, partial]
    additionalProperties: false
required: [gallery, centres, figure1, figure2, figure4, limits, solver_agreement, support_growth,
           robustness, table1, figure6, bench_solvers, applications, hard_meshes, graphs, point_clouds]
additionalProperties: false
