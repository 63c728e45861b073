# The simulated camera (dockbot/world/camera.py): what the eye sees with perception=vision.
# The default scene is the default test photo, which neither the vision nor the where phase sees (README,
# "The protocol"); deploy.py warns when a texture is a photo the eye trained or validated on.
table_photo: flower.jpg      # a bundled photo (file name) or a path; null: a plain table
floor_photo: flower.jpg
texels_per_pixel: 2.0        # photo pixels per pixel of the visual field
table_colour: [0.55, 0.42, 0.3]
floor_colour: [0.35, 0.35, 0.38]
texture_contrast: 0.5        # 0: plain colours; 1: the photos as they are
edge_width: 0.5              # px: the darker strip along the table edge
orange_radius: 2.0           # px
orange_hue_deg: 27.0
orange_saturation: 0.9
orange_value: 0.85
orange_highlight: 0.3
orange_shading: 0.5           # darker away from the light, as the where phase's default orange
light_deg: 225.0             # where the light comes from in the image (0: right, 90: below)
perspective: 0.0             # camera tilt: 0 looks straight down (the paper); toward 1 far rows compress
brightness: [1.0, 1.0]       # a gain drawn per image from this range
gradient: 0.0                # lighting gradient across the image
noise: 0.0                   # std of Gaussian sensor noise
supersampling: 3
distractors: 0               # flat orange bars and ellipses, red and yellow discs lying around the target
distractor_seed: 0           # their places, shapes and colours
distractor_spread: 14.0      # px: within this distance of the target, each at least 4 px clear of it
