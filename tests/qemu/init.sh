#!/bin/busybox sh
# /init of the test initramfs (see make-initramfs.sh): mount, load modules, run the test, report.
/bin/busybox --install -s /bin
export PATH=/bin:/usr/bin:/usr/local/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
mount -t tmpfs tmp /tmp
status=0
while read -r module args; do
  [ -n "$module" ] || continue
  # shellcheck disable=SC2086 # module arguments are words
  if ! insmod "/modules/$module" $args; then
    echo "AAM-QEMU: insmod $module $args failed"
    status=1
  fi
done < /modules/load.list
if [ "$status" = 0 ]; then
  sh /test/run.sh
  status=$?
fi
echo "AAM-QEMU-EXIT $status"
sync
poweroff -f
