# CascadingLockDoor: two 6x6 rooms behind MultiLockDoors (8 x 15), 74 positions.
# More rooms: env.id=CARRT/CascadingLockDoor-3-v0 (or -4-v0).
name: cascading_lock_door
id: CARRT/CascadingLockDoor-v0
kwargs: {}
