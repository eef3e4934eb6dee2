# The thesis's published numbers (Chapter 5), transcribed once from thesis.md
# ("A divide-et-impera approach to path planning for ground covering with an UAV").
# Read by dicpp.report.thesis; every number is as printed (cell units, seconds).
#
# Transcription rules:
# * Tables 5.2-5.7: "whole_map" is the first block ("Results with 2-height
#   algorithm": CPP on the entire map), columns cost h1, h1,2 .. h1,5, i.e.
#   two_level 1..5. "merge1" / "merge2" are the 5 x 5 grids: rows SingleHeight
#   h1..h5 of the type-1 zone ("SingEight1".."SingEight5"), columns TwoHeights
#   h1, h1,2 .. h1,5 of the type-2 zone. LaTeX bold in the source
#   ($\mathbf{3 5 0 . 8 7 1 3}$ = 350.8713) and stray "\mid" / "\|" were dropped;
#   the bold marks per-row minima in Table 5.3 only and carries no data.
# * Tables 5.8-5.10: decimal commas ("119,015 sec") read as decimal points
#   (119.015 s). Heights "Single_h5, Two_h1,4" -> single_level 5, two_level 4;
#   "Two_h1,1" (Table 5.9, B 85) -> two_level 1 (h1 alone).
# * Table 5.10's caption in the source repeats Table 5.9's ("found by the Merge
#   Algorithm 2"); its block title and section 5.3.5 say it is the TSP over the
#   union of the zones' covering points, so it is recorded as method tsp_union.
# * Where a summary entry disagrees with its own grid (dicpp.report.thesis
#   lists them at run time), both are kept as printed.
source: thesis.md, Chapter 5 (Tables 5.2-5.10)
env_sizes:           # Table 5.1, rows x columns of the 2D grids
  A: [60, 70]
  B: [80, 70]
  C: [63, 71]
levels: [1, 2, 3, 4, 5]
grids:
  - table: "5.2"
    env: A
    alpha_deg: 60
    thesis_md_line: 738
    whole_map: [1135.9151, 613.9418, 479.0015, 426.7281, 469.0775]
    merge1:
      - [1260.3845, 990.5457, 943.8797, 931.6059, 960.0786]
      - [981.6202, 685.7205, 649.0638, 579.2133, 659.7604]
      - [900.5088, 574.4583, 520.6913, 505.6983, 555.5524]
      - [847.6542, 536.3045, 482.5376, 467.5446, 507.3987]
      - [803.339, 521.9893, 468.2224, 453.2294, 520.9815]
    merge2:
      - [1121.8723, 911.9299, 885.3924, 814.4777, 888.6609]
      - [859.5627, 629.5705, 618.1039, 567.1327, 623.3047]
      - [785.1672, 512.3199, 464.1151, 503.9135, 533.7238]
      - [757.8401, 482.705, 431.8854, 434.4963, 464.695]
      - [755.1784, 469.246, 418.5112, 408.0476, 459.0962]
  - table: "5.3"
    env: A
    alpha_deg: 85
    thesis_md_line: 764
    whole_map: [366.8773, 287.4305, 312.7131, 347.265, 352.257]
    merge1:
      - [395.2571, 354.5934, 350.8713, 356.5019, 434.8559]
      - [363.6192, 355.9169, 327.4895, 380.6969, 376.1821]
      - [368.8093, 311.107, 332.6796, 379.7168, 381.3722]
      - [401.4152, 343.7129, 365.2855, 410.7659, 413.9781]
      - [391.3952, 333.6929, 355.2655, 404.2225, 403.9581]
    merge2:
      - [318.5742, 337.5679, 346.2264, 328.3108, 410.746]
      - [317.0689, 342.8023, 419.7275, 312.6508, 371.1372]
      - [329.84, 268.3715, 311.0179, 281.642, 363.5605]
      - [336.079, 300.2398, 326.5274, 326.3954, 391.0104]
      - [338.4103, 302.2258, 324.9596, 307.2878, 388.2201]
  - table: "5.4"
    env: B
    alpha_deg: 60
    thesis_md_line: 800
    whole_map: [1082.9853, 655.6984, 537.7494, 485.6224, 525.3479]
    merge1:
      - [1153.1592, 920.9133, 830.7629, 812.5528, 863.7998]
      - [1017.2754, 727.7656, 656.4581, 648.133, 710.5606]
      - [944.4761, 675.3497, 625.4589, 589.71471, 653.5303]
      - [909.8902, 628.2992, 590.8226, 576.4279, 603.8985]
      - [919.0005, 620.4854, 570.7592, 562.2253, 596.807]
    merge2:
      - [1094.0253, 859.2474, 816.6287, 809.8505, 841.3824]
      - [922.4969, 677.6926, 647.094, 640.2957, 664.5666]
      - [870.6769, 620.0147, 571.366, 569.4752, 608.9132]
      - [822.8105, 569.961, 520.2932, 488.4063, 562.4777]
      - [798.952, 585.2586, 482.8592, 502.8436, 559.3134]
  - table: "5.5"
    env: B
    alpha_deg: 85
    thesis_md_line: 824
    whole_map: [390.306, 348.7825, 365.2342, 358.2449, 363.3426]
    merge1:
      - [541.2642, 536.9533, 536.9958, 544.1752, 533.8881]
      - [566.1608, 553.0682, 568.184, 576.5365, 537.4695]
      - [587.1449, 570.8453, 588.126, 596.4028, 555.7753]
      - [574.8739, 570.3498, 570.1987, 577.1941, 565.7908]
      - [565.8822, 561.2862, 558.1052, 564.7776, 563.6747]
    merge2:
      - [425.9936, 445.7524, 467.9127, 473.7134, 476.8786]
      - [416.0002, 468.7828, 459.9214, 466.2329, 472.868]
      - [419.5755, 464.7465, 464.0838, 469.2323, 474.76]
      - [430.5171, 474.658, 466.2287, 477.8185, 482.9152]
      - [435.2204, 479.0014, 471.5643, 479.9337, 480.7143]
  - table: "5.6"
    env: C
    alpha_deg: 60
    thesis_md_line: 862
    whole_map: [993.108, 553.1403, 449.9711, 440.9308, 423.2185]
    merge1:
      - [1018.8887, 744.2128, 676.3749, 674.6393, 658.2405]
      - [905.3447, 634.6412, 547.1454, 561.8577, 545.4589]
      - [897.3258, 625.6625, 521.7925, 542.6041, 520.106]
      - [871.7413, 600.078, 518.4575, 523.2383, 494.5215]
      - [857.3932, 585.7299, 495.333, 497.9647, 512.7477]
    merge2:
      - [960.5906, 719.5033, 647.6455, 637.6901, 647.4389]
      - [849.5283, 582.5113, 542.5369, 531.9106, 499.3295]
      - [835.4182, 561.5676, 465.0597, 486.3601, 464.0007]
      - [804.2014, 548.7517, 449.6981, 460.5839, 455.5957]
      - [788.7397, 528.3, 431.2133, 445.8455, 419.1476]
  - table: "5.7"
    env: C
    alpha_deg: 85
    thesis_md_line: 886
    whole_map: [348.1252, 274.0452, 253.5698, 268.2682, 276.9552]
    merge1:
      - [398.2015, 334.2426, 311.9353, 334.8074, 383.6234]
      - [352.619, 309.2252, 306.9228, 329.7949, 333.0219]
      - [380.4107, 320.6568, 310.8015, 333.6736, 382.1596]
      - [386.7044, 328.1405, 318.2852, 351.1573, 389.6433]
      - [390.3236, 331.0177, 321.1624, 344.0345, 392.5205]
    merge2:
      - [333.3615, 330.7866, 311.5033, 305.7504, 373.3984]
      - [306.641, 288.4127, 302.9018, 294.4379, 332.0501]
      - [308.4737, 283.3438, 283.5136, 322.5556, 330.4208]
      - [333.3524, 282.3175, 294.3332, 343.7993, 358.7993]
      - [332.3116, 288.0087, 304.0844, 298.2785, 336.9355]
summaries:
  - table: "5.8"
    method: merge1
    title: Minimum-cost tour with Merge Algorithm 1
    rows:
      - {env: A, alpha_deg: 60, cost: 453.2294, single_level: 5, two_level: 4, seconds: 119.015}
      - {env: A, alpha_deg: 85, cost: 311.107, single_level: 3, two_level: 2, seconds: 72.38}
      - {env: B, alpha_deg: 60, cost: 562.2253, single_level: 5, two_level: 4, seconds: 130.7115}
      - {env: B, alpha_deg: 85, cost: 533.8881, single_level: 1, two_level: 5, seconds: 69.752}
      - {env: C, alpha_deg: 60, cost: 306.9228, single_level: 2, two_level: 3, seconds: 135.392}
      - {env: C, alpha_deg: 85, cost: 318.2447, single_level: 2, two_level: 2, seconds: 68.2143}
  - table: "5.9"
    method: merge2
    title: Minimum-cost tour with Merge Algorithm 2
    rows:
      - {env: A, alpha_deg: 60, cost: 408.0476, single_level: 5, two_level: 4, seconds: 134.8525}
      - {env: A, alpha_deg: 85, cost: 268.3715, single_level: 3, two_level: 2, seconds: 84.0}
      - {env: B, alpha_deg: 60, cost: 482.8592, single_level: 5, two_level: 3, seconds: 145.3227}
      - {env: B, alpha_deg: 85, cost: 416.0002, single_level: 1, two_level: 1, seconds: 81.1896}
      - {env: C, alpha_deg: 60, cost: 419.1476, single_level: 5, two_level: 5, seconds: 146.6181}
      - {env: C, alpha_deg: 85, cost: 320.613, single_level: 4, two_level: 2, seconds: 282.3175}
  - table: "5.10"
    method: tsp_union
    title: Minimum-cost tour with TSP solution
    rows:
      - {env: A, alpha_deg: 60, cost: 214.15, single_level: 4, two_level: 3, seconds: 133.7003}
      - {env: A, alpha_deg: 85, cost: 184.42, single_level: 3, two_level: 2, seconds: 69.574}
      - {env: B, alpha_deg: 60, cost: 219.0, single_level: 5, two_level: 5, seconds: 174.3227}
      - {env: B, alpha_deg: 85, cost: 118.53, single_level: 5, two_level: 5, seconds: 68.0}
      - {env: C, alpha_deg: 60, cost: 228.54, single_level: 5, two_level: 4, seconds: 171.3855}
      - {env: C, alpha_deg: 85, cost: 123.04, single_level: 3, two_level: 2, seconds: 69.3174}
# Published results that thesis.md does not contain as numbers.
missing:
  - what: Figures 5.4, 5.10, 5.13 (bar charts of computational time per environment)
    why: only the captions are in thesis.md; the bar heights are not given in the text
  - what: computational time of the whole-map CPP and of every non-optimal cell
    why: Tables 5.2-5.7 give costs only; times are published for the optimal tours (5.8-5.10)
  - what: numbers of covering points
    why: not tabulated in the thesis
