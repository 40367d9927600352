# Default reproduction run: every figure and table at the sizes this machine runs in 30 minutes.
results: results
figures: paper_figures
work: work
gallery: [bunny, bunny10k, cow, bone, airplane, human, human-pose-1, human-pose-2, human-pose-3,
          human-pose-4, human-pose-5, sphere, torus, patch]
render:
  size: 400
