occlusion_mask: [1, 0]
