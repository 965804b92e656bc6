# channels of modality joint_position (from the dataset's channel table)
name: joint_position
