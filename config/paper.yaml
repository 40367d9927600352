# Paper-scale sizes (Table 1 up to 53K vertices, the 50K-to-5K decimation); about 2 hours here.
results: results
figures: paper_figures
work: work
gallery: [bunny, bunny10k, cow, bone, airplane, human, human-pose-1, human-pose-2, human-pose-3,
          human-pose-4, human-pose-5, sphere, torus, patch]
render:
  size: 400
