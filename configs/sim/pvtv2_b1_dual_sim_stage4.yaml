# The demo model's fourth stage: a short fine-tune of the third stage (pvtv2_b1_dual_sim_stage3.yaml)
# at half its learning rate, with 3000 more whole-room views of another seed (12000 images for the
# transparency head; the close-ups stay, so their score holds).
#   t4t sim dataset --format trans10k --out data/t10k_room3 --train 3000 --val 100 --test 200 --size 96x128 --seed 19 --room-views 1
#   for s in train validation; do mkdir -p data/t10k_mix4/$s; cp -rl data/t10k/$s/. data/t10k_room/$s/. data/t10k_room2/$s/. data/t10k_room3/$s/. data/t10k_mix4/$s/; done
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage4.yaml --data-root data/t10k_mix4 --data-root2 data/s2d \
#             --init runs/demo3/best.pth --out runs/demo4
# (2 epochs = 3000 iterations, 36 min on 2 cores; then ship runs/demo4/best.pth as in the first stage's file)
# Everything else as in the first stage's file.
_BASE_: pvtv2_b1_dual_sim.yaml
TRAIN:
    EPOCHS: 2
    MODEL_SAVE_DIR: 'runs/demo4'
SOLVER:
    LR: 0.0001
    WARMUP:
        EPOCHS: 0.05
        FACTOR: 0.1
        METHOD: "linear"
