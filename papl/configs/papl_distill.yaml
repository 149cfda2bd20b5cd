# papl_distill: the second stage (Sec. IV-B): DAgger estimators for a trained teacher.
#   python scripts/train.py --task papl_distill --teacher logs/papl/<run>
# Every key but camera.* and distill.* comes from the teacher's own config.yaml (so the teacher's
# networks and task are rebuilt as trained); these two sections come from here and base.yaml.
inherit: papl.yaml

env:
  num_envs: 16                 # in-process (the belly camera needs the PyBullet world)
