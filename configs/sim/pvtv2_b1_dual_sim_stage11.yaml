# The demo model's eleventh stage: fine-tune the tenth (pvtv2_b1_dual_sim_stage10.yaml) for one pass over
# 64000 further transparency images it has never seen (close-ups of seed 71, 12.5% whole-room views of
# seed 73) and 16000 general views (seed 72), with stage 10's batches (8 + 2), learning rate and
# hard-pixel loss.
#   t4t sim dataset --format trans10k     --out data/t10k_c11    --train 56000 --val 100 --test 200 --size 128x128 --seed 71
#   t4t sim dataset --format trans10k     --out data/t10k_room11 --train 8000  --val 100 --test 200 --size 96x128  --seed 73 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d11       --train 16000 --val 100 --test 200 --size 128x128 --seed 72
#   t4t sim dataset --format stanford2d3d --out data/s2d         --train 0     --val 100 --test 200 --size 128x128 --seed 12  # the first stage's data/s2d: only its areas 5a/5b are used
#   for s in train validation; do mkdir -p data/t10k_mix11/$s; for d in t10k_c11 t10k_room11; do cp -rl data/$d/$s/. data/t10k_mix11/$s/; done; done
#   for a in area_1 area_2 area_3 area_4 area_6; do mkdir -p data/s2d_mix11/$a; cp -rl data/s2d11/$a/. data/s2d_mix11/$a/; done
#   cp -rl data/s2d/area_5a data/s2d/area_5b data/s2d_mix11/
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage11.yaml --data-root data/t10k_mix11 --data-root2 data/s2d_mix11 \
#             --init models/demo/t4t_demo.pth --out runs/demo11
# (--init: the shipped stage-10 weights, float16, loaded as float32)
# (64000 + 16000 images, 1 epoch = 8000 iterations; then ship runs/demo11/best.pth as in the first stage's file)
# Everything else as in stage 10's file (and, through its _BASE_, the first stage's).
_BASE_: pvtv2_b1_dual_sim_stage10.yaml
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo11'
