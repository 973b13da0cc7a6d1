"""Blender user interface: settings, operators and the sidebar panel. No math and no bpy data
manipulation here beyond reading settings: everything is delegated to motion_align.blender."""
