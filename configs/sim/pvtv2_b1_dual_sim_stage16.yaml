# The demo model's sixteenth stage: stage 15 (pvtv2_b1_dual_sim_stage15.yaml, 192x192) again for two
# passes, over the 7000 transparency images of stage 15's data it did not use (close-ups 8000-13999 of
# seed 91, room views 1000-1999 of seed 93) beside the same 4000 general views, at half its learning rate.
#   (the data: the dataset commands at the top of pvtv2_b1_dual_sim_stage15.yaml, then)
#   H=data/t10k_mix16; mkdir -p $H/train/images $H/train/masks_12 $H/validation
#   for d in t10k_c15 t10k_room15; do cp -rl data/$d/validation/. $H/validation/; done
#   for i in $(seq -f %07g 8000 13999); do ln data/t10k_c15/train/images/sim_91_$i.jpg $H/train/images/; ln data/t10k_c15/train/masks_12/sim_91_${i}_mask.png $H/train/masks_12/; done
#   for i in $(seq -f %07g 1000 1999);  do ln data/t10k_room15/train/images/sim_93_$i.jpg $H/train/images/; ln data/t10k_room15/train/masks_12/sim_93_${i}_mask.png $H/train/masks_12/; done
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage16.yaml --data-root data/t10k_mix16 --data-root2 data/s2d_mix15 \
#             --init runs/demo15/t4t_demo15.pth --out runs/demo16
# (--init: stage 15's best.pth converted to float16 as the first stage's file says; 1 epoch = 875 iterations, 2 epochs)
_BASE_: pvtv2_b1_dual_sim_stage15.yaml
SEED: 16
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo16'
SOLVER:
    LR: 0.00005
